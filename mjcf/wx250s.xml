<!--
  wx250s: imported by `nlhinf import-robot` from menagerie:trossen_wx250s (MuJoCo Menagerie trossen_wx250s/wx250s.xml).
  Every inertial number is the source's text; fixed and locked joints are welded bodies; the capsules
  are drawn between joint origins (massless, no contacts). The card beside this file lists what the
  benchmark perturbs; mjcf/README.md states the contract.
-->
<mujoco model="wx250s">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true" inertiafromgeom="false"/>
  <!-- timestep and integrator are overridden from the scenario file -->
  <option timestep="0.001" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>
  <default>
    <default class="visual">
      <geom type="capsule" contype="0" conaffinity="0" group="2" density="0" material="link"/>
    </default>
  </default>
  <asset>
    <material name="link" rgba="0.55 0.6 0.68 1"/>
    <material name="joint" rgba="0.15 0.15 0.15 1"/>
  </asset>
  <worldbody>
    <light name="key" pos="1 -2 3" dir="-0.3 0.6 -0.8" directional="true"/>
    <body name="wx250s_base_link" pos="0.0 0.0 0.0">
      <inertial pos="-0.0380446 0.000613892 0.0193354" mass="0.538736" quat="0.5092919156421674 0.4908869186907248 -0.4963589177843566 0.5032689166398018" diaginertia="0.00252518 0.00211519 0.000690737"/>
      <geom class="visual" fromto="0 0 0 0.0 0.0 0.072" size="0.0204"/>
      <body name="wx250s_shoulder_link" pos="0.0 0.0 0.072">
        <joint name="waist" axis="0.0 0.0 1.0" armature="0.1" range="-3.14158 3.14158" frictionloss="0.1"/>
        <geom class="visual" type="sphere" size="0.0286" material="joint"/>
        <inertial pos="2.23482e-05 4.14609e-05 0.0066287" mass="0.480879" quat="0.013035204212848069 0.706387228297311 0.012996004200179016 0.707586228684816" diaginertia="0.000588946 0.000555655 0.000378999"/>
        <geom class="visual" fromto="0 0 0 0.0 0.0 0.03865" size="0.0204"/>
        <body name="wx250s_upper_arm_link" pos="0.0 0.0 0.03865">
          <joint name="shoulder" axis="0.0 1.0 0.0" armature="0.1" range="-1.88496 1.98968" frictionloss="0.1"/>
          <geom class="visual" type="sphere" size="0.0286" material="joint"/>
          <inertial pos="0.0171605 2.725e-07 0.191323" mass="0.430811" quat="0.7055386085885323 0.047066673888833746 -0.047066673888833746 0.7055386085885323" diaginertia="0.00364425 0.003463 0.000399348"/>
          <geom class="visual" fromto="0 0 0 0.04975 0.0 0.25" size="0.0204"/>
          <body name="wx250s_upper_forearm_link" pos="0.04975 0.0 0.25">
            <joint name="elbow" axis="0.0 1.0 0.0" armature="0.1" range="-2.14675 1.6057" frictionloss="0.1"/>
            <geom class="visual" type="sphere" size="0.0286" material="joint"/>
            <inertial pos="0.107963 0.000115876 0.0" mass="0.234589" quat="0.0009808291400020634 0.7071061009312521 -0.0009808291400020634 0.7071061009312521" diaginertia="0.000888 0.000887807 3.97035e-05"/>
            <geom class="visual" fromto="0 0 0 0.175 0.0 0.0" size="0.0204"/>
            <body name="wx250s_lower_forearm_link" pos="0.175 0.0 0.0">
              <joint name="forearm_roll" axis="1.0 0.0 0.0" armature="0.1" range="-3.14158 3.14158" frictionloss="0.1"/>
              <geom class="visual" type="sphere" size="0.0286" material="joint"/>
              <inertial pos="0.0374395 0.00522252 0.0" mass="0.220991" quat="-0.07325114198352242 0.7033024030942236 0.07325114198352242 0.7033024030942236" diaginertia="0.0001834 0.000172527 5.88633e-05"/>
              <geom class="visual" fromto="0 0 0 0.075 0.0 0.0" size="0.0204"/>
              <body name="wx250s_wrist_link" pos="0.075 0.0 0.0">
                <joint name="wrist_angle" axis="0.0 1.0 0.0" armature="0.1" range="-1.74533 2.14675" frictionloss="0.1"/>
                <geom class="visual" type="sphere" size="0.0286" material="joint"/>
                <inertial pos="0.04236 -1.0663e-05 0.010577" mass="0.084957" quat="0.6087211380275337 0.3634970824229728 -0.359175081442959 0.606895137613488" diaginertia="3.29057e-05 3.082e-05 2.68343e-05"/>
                <geom class="visual" fromto="0 0 0 0.065 0.0 0.0" size="0.0204"/>
                <body name="wx250s_gripper_link" pos="0.065 0.0 0.0">
                  <joint name="wrist_rotate" axis="1.0 0.0 0.0" armature="0.1" range="-3.14158 3.14158" frictionloss="0.1"/>
                  <geom class="visual" type="sphere" size="0.0286" material="joint"/>
                  <inertial pos="0.0325296 4.2061e-07 0.0090959" mass="0.110084" quat="0.5460810709419426 0.4196260545140439 0.6280100815854229 0.36237104707598816" diaginertia="0.00307592 0.00307326 0.0030332"/>
                  <geom class="visual" fromto="0 0 0 0.066 0.0 0.0" size="0.0204"/>
                  <geom class="visual" fromto="0 0 0 0.066 0.0 0.0" size="0.0204"/>
                  <body name="wx250s_left_finger_link" pos="0.066 0.015 0.0" quat="1.0 0.0 0.0 0.0">
                    <inertial pos="0.013816 0.0 0.0" mass="0.016246" quat="0.7053841761694308 0.7053841761694308 -0.049327112319427616 -0.049327112319427616" diaginertia="4.79509e-06 3.7467e-06 1.48651e-06"/>
                  </body>
                  <body name="wx250s_right_finger_link" pos="0.066 -0.015 0.0" quat="1.0 0.0 0.0 0.0">
                    <inertial pos="0.013816 0.0 0.0" mass="0.016246" quat="0.7053841761694308 0.7053841761694308 0.049327112319427616 0.049327112319427616" diaginertia="4.79509e-06 3.7467e-06 1.48651e-06"/>
                  </body>
                  <site name="flange" size="0.0204"/>
                  <!-- Payload carrier: massless until a scenario's payload is picked up. -->
                  <body name="payload">
                    <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="waist" joint="waist" gear="1" ctrllimited="true" ctrlrange="-35.0 35.0"/>
    <motor name="shoulder" joint="shoulder" gear="1" ctrllimited="true" ctrlrange="-35.0 35.0"/>
    <motor name="elbow" joint="elbow" gear="1" ctrllimited="true" ctrlrange="-35.0 35.0"/>
    <motor name="forearm_roll" joint="forearm_roll" gear="1" ctrllimited="true" ctrlrange="-35.0 35.0"/>
    <motor name="wrist_angle" joint="wrist_angle" gear="1" ctrllimited="true" ctrlrange="-35.0 35.0"/>
    <motor name="wrist_rotate" joint="wrist_rotate" gear="1" ctrllimited="true" ctrlrange="-35.0 35.0"/>
  </actuator>
  <sensor>
    <jointpos name="waist_pos" joint="waist"/>
    <jointpos name="shoulder_pos" joint="shoulder"/>
    <jointpos name="elbow_pos" joint="elbow"/>
    <jointpos name="forearm_roll_pos" joint="forearm_roll"/>
    <jointpos name="wrist_angle_pos" joint="wrist_angle"/>
    <jointpos name="wrist_rotate_pos" joint="wrist_rotate"/>
    <jointvel name="waist_vel" joint="waist"/>
    <jointvel name="shoulder_vel" joint="shoulder"/>
    <jointvel name="elbow_vel" joint="elbow"/>
    <jointvel name="forearm_roll_vel" joint="forearm_roll"/>
    <jointvel name="wrist_angle_vel" joint="wrist_angle"/>
    <jointvel name="wrist_rotate_vel" joint="wrist_rotate"/>
    <framepos name="flange_pos" objtype="site" objname="flange"/>
  </sensor>
  <keyframe>
    <key name="home" qpos="0.0 -0.96 1.16 0.0 -0.3 0.0"/>
  </keyframe>
</mujoco>
