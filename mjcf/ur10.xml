<!--
  ur10: imported by `nlhinf import-robot` from ur10.urdf.
  Every inertial number is the source's text; fixed and locked joints are welded bodies; the capsules
  are drawn between joint origins (massless, no contacts). The card beside this file lists what the
  benchmark perturbs; mjcf/README.md states the contract.
-->
<mujoco model="ur10">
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
      <inertial pos="0.0 0.0 0.0" mass="4.0" diaginertia="0.0061063308908 0.0061063308908 0.01125"/>
      <geom class="visual" fromto="0 0 0 0.0 0.0 0.1273" size="0.0536"/>
      <body name="shoulder_link" pos="0.0 0.0 0.1273">
        <joint name="shoulder_pan_joint" axis="0 0 1" range="-6.28318530718 6.28318530718"/>
        <geom class="visual" type="sphere" size="0.075" material="joint"/>
        <inertial pos="0.0 0.0 0.0" mass="7.778" diaginertia="0.0314743125769 0.0314743125769 0.021875625"/>
        <geom class="visual" fromto="0 0 0 0.0 0.220941 0.0" size="0.0536"/>
        <body name="upper_arm_link" pos="0.0 0.220941 0.0" euler="0.0 1.57079632679 0.0">
          <joint name="shoulder_lift_joint" axis="0 1 0" range="-6.28318530718 6.28318530718"/>
          <geom class="visual" type="sphere" size="0.075" material="joint"/>
          <inertial pos="0.0 0.0 0.306" mass="12.93" diaginertia="0.421753803798 0.421753803798 0.036365625"/>
          <geom class="visual" fromto="0 0 0 0.0 -0.1719 0.612" size="0.0536"/>
          <body name="forearm_link" pos="0.0 -0.1719 0.612">
            <joint name="elbow_joint" axis="0 1 0" range="-3.14159265359 3.14159265359"/>
            <geom class="visual" type="sphere" size="0.075" material="joint"/>
            <inertial pos="0.0 0.0 0.28615" mass="3.87" diaginertia="0.111069694097 0.111069694097 0.010884375"/>
            <geom class="visual" fromto="0 0 0 0.0 0.0 0.5723" size="0.0536"/>
            <body name="wrist_1_link" pos="0.0 0.0 0.5723" euler="0.0 1.57079632679 0.0">
              <joint name="wrist_1_joint" axis="0 1 0" range="-6.28318530718 6.28318530718"/>
              <geom class="visual" type="sphere" size="0.075" material="joint"/>
              <inertial pos="0.0 0.0 0.0" mass="1.96" diaginertia="0.0051082479567 0.0051082479567 0.0055125"/>
              <geom class="visual" fromto="0 0 0 0.0 0.1149 0.0" size="0.0536"/>
              <body name="wrist_2_link" pos="0.0 0.1149 0.0">
                <joint name="wrist_2_joint" axis="0 0 1" range="-6.28318530718 6.28318530718"/>
                <geom class="visual" type="sphere" size="0.075" material="joint"/>
                <inertial pos="0.0 0.0 0.0" mass="1.96" diaginertia="0.0051082479567 0.0051082479567 0.0055125"/>
                <geom class="visual" fromto="0 0 0 0.0 0.0 0.1157" size="0.0536"/>
                <body name="wrist_3_link" pos="0.0 0.0 0.1157">
                  <joint name="wrist_3_joint" axis="0 1 0" range="-6.28318530718 6.28318530718"/>
                  <geom class="visual" type="sphere" size="0.075" material="joint"/>
                  <inertial pos="0.0 0.0 0.0" mass="0.202" diaginertia="0.000526462289415 0.000526462289415 0.000568125"/>
                  <geom class="visual" fromto="0 0 0 0.0 0.0922 0.0" size="0.0536"/>
                  <geom class="visual" fromto="0 0 0 0.0 0.0922 0.0" size="0.0536"/>
                  <body name="ee_link" pos="0.0 0.0922 0.0" euler="0.0 0.0 1.57079632679">
                    <inertial pos="0 0 0" mass="0.0" diaginertia="0.0 0.0 0.0"/>
                  </body>
                  <body name="tool0" pos="0 0.0922 0" euler="-1.57079632679 0 0">
                    <inertial pos="0 0 0" mass="0.0" diaginertia="0.0 0.0 0.0"/>
                  </body>
                  <site name="flange" size="0.0536"/>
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
        <inertial pos="0 0 0" mass="0.0" diaginertia="0.0 0.0 0.0"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder_pan_joint" joint="shoulder_pan_joint" gear="1" ctrllimited="true" ctrlrange="-330.0 330.0"/>
    <motor name="shoulder_lift_joint" joint="shoulder_lift_joint" gear="1" ctrllimited="true" ctrlrange="-330.0 330.0"/>
    <motor name="elbow_joint" joint="elbow_joint" gear="1" ctrllimited="true" ctrlrange="-150.0 150.0"/>
    <motor name="wrist_1_joint" joint="wrist_1_joint" gear="1" ctrllimited="true" ctrlrange="-54.0 54.0"/>
    <motor name="wrist_2_joint" joint="wrist_2_joint" gear="1" ctrllimited="true" ctrlrange="-54.0 54.0"/>
    <motor name="wrist_3_joint" joint="wrist_3_joint" gear="1" ctrllimited="true" ctrlrange="-54.0 54.0"/>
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
