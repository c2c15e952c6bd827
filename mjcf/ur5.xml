<!--
  ur5: imported by `nlhinf import-robot` from ur5.urdf.
  Every inertial number is the source's text; fixed and locked joints are welded bodies; the capsules
  are drawn between joint origins (massless, no contacts). The card beside this file lists what the
  benchmark perturbs; mjcf/README.md states the contract.
-->
<mujoco model="ur5">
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
    <body name="base_link" pos="0.0 0.0 0.0">
      <inertial pos="0.0 0.0 0.0" mass="4.0" diaginertia="0.00443333156 0.00443333156 0.0072"/>
      <geom class="visual" fromto="0 0 0 0.0 0.0 0.089159" size="0.0374"/>
      <body name="shoulder_link" pos="0.0 0.0 0.089159">
        <joint name="shoulder_pan_joint" axis="0 0 1" range="-6.28318530718 6.28318530718"/>
        <geom class="visual" type="sphere" size="0.0524" material="joint"/>
        <inertial pos="0.0 0.0 0.0" mass="3.7" diaginertia="0.010267495893 0.010267495893 0.00666"/>
        <geom class="visual" fromto="0 0 0 0.0 0.13585 0.0" size="0.0374"/>
        <body name="upper_arm_link" pos="0.0 0.13585 0.0" euler="0.0 1.57079632679 0.0">
          <joint name="shoulder_lift_joint" axis="0 1 0" range="-6.28318530718 6.28318530718"/>
          <geom class="visual" type="sphere" size="0.0524" material="joint"/>
          <inertial pos="0.0 0.0 0.28" mass="8.393" diaginertia="0.22689067591 0.22689067591 0.0151074"/>
          <geom class="visual" fromto="0 0 0 0.0 -0.1197 0.425" size="0.0374"/>
          <body name="forearm_link" pos="0.0 -0.1197 0.425">
            <joint name="elbow_joint" axis="0 1 0" range="-3.14159265359 3.14159265359"/>
            <geom class="visual" type="sphere" size="0.0524" material="joint"/>
            <inertial pos="0.0 0.0 0.25" mass="2.275" diaginertia="0.049443313556 0.049443313556 0.004095"/>
            <geom class="visual" fromto="0 0 0 0.0 0.0 0.39225" size="0.0374"/>
            <body name="wrist_1_link" pos="0.0 0.0 0.39225" euler="0.0 1.57079632679 0.0">
              <joint name="wrist_1_joint" axis="0 1 0" range="-6.28318530718 6.28318530718"/>
              <geom class="visual" type="sphere" size="0.0524" material="joint"/>
              <inertial pos="0.0 0.0 0.0" mass="1.219" diaginertia="0.111172755531 0.111172755531 0.21942"/>
              <geom class="visual" fromto="0 0 0 0.0 0.093 0.0" size="0.0374"/>
              <body name="wrist_2_link" pos="0.0 0.093 0.0">
                <joint name="wrist_2_joint" axis="0 0 1" range="-6.28318530718 6.28318530718"/>
                <geom class="visual" type="sphere" size="0.0524" material="joint"/>
                <inertial pos="0.0 0.0 0.0" mass="1.219" diaginertia="0.111172755531 0.111172755531 0.21942"/>
                <geom class="visual" fromto="0 0 0 0.0 0.0 0.09465" size="0.0374"/>
                <body name="wrist_3_link" pos="0.0 0.0 0.09465">
                  <joint name="wrist_3_joint" axis="0 1 0" range="-6.28318530718 6.28318530718"/>
                  <geom class="visual" type="sphere" size="0.0524" material="joint"/>
                  <inertial pos="0.0 0.0 0.0" mass="0.1879" diaginertia="0.0171364731454 0.0171364731454 0.033822"/>
                  <geom class="visual" fromto="0 0 0 0.0 0.0823 0.0" size="0.0374"/>
                  <geom class="visual" fromto="0 0 0 0.0 0.0823 0.0" size="0.0374"/>
                  <body name="ee_link" pos="0.0 0.0823 0.0" euler="0.0 0.0 1.57079632679">
                    <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
                  </body>
                  <body name="tool0" pos="0 0.0823 0" euler="-1.57079632679 0 0">
                    <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
                  </body>
                  <site name="flange" size="0.0374"/>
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
      <body name="base" pos="0 0 0" euler="0 0 -3.14159265359">
        <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder_pan_joint" joint="shoulder_pan_joint" gear="1" ctrllimited="true" ctrlrange="-150.0 150.0"/>
    <motor name="shoulder_lift_joint" joint="shoulder_lift_joint" gear="1" ctrllimited="true" ctrlrange="-150.0 150.0"/>
    <motor name="elbow_joint" joint="elbow_joint" gear="1" ctrllimited="true" ctrlrange="-150.0 150.0"/>
    <motor name="wrist_1_joint" joint="wrist_1_joint" gear="1" ctrllimited="true" ctrlrange="-28.0 28.0"/>
    <motor name="wrist_2_joint" joint="wrist_2_joint" gear="1" ctrllimited="true" ctrlrange="-28.0 28.0"/>
    <motor name="wrist_3_joint" joint="wrist_3_joint" gear="1" ctrllimited="true" ctrlrange="-28.0 28.0"/>
  </actuator>
  <sensor>
    <jointpos name="shoulder_pan_joint_pos" joint="shoulder_pan_joint"/>
    <jointpos name="shoulder_lift_joint_pos" joint="shoulder_lift_joint"/>
    <jointpos name="elbow_joint_pos" joint="elbow_joint"/>
    <jointpos name="wrist_1_joint_pos" joint="wrist_1_joint"/>
    <jointpos name="wrist_2_joint_pos" joint="wrist_2_joint"/>
    <jointpos name="wrist_3_joint_pos" joint="wrist_3_joint"/>
    <jointvel name="shoulder_pan_joint_vel" joint="shoulder_pan_joint"/>
    <jointvel name="shoulder_lift_joint_vel" joint="shoulder_lift_joint"/>
    <jointvel name="elbow_joint_vel" joint="elbow_joint"/>
    <jointvel name="wrist_1_joint_vel" joint="wrist_1_joint"/>
    <jointvel name="wrist_2_joint_vel" joint="wrist_2_joint"/>
    <jointvel name="wrist_3_joint_vel" joint="wrist_3_joint"/>
    <framepos name="flange_pos" objtype="site" objname="flange"/>
  </sensor>
  <keyframe>
    <key name="home" qpos="0.0 0.0 0.0 0.0 0.0 0.0"/>
  </keyframe>
</mujoco>
