<!--
  so101_new_calib: imported by `nlhinf import-robot` from so101.urdf.
  Every inertial number is the source's text; fixed and locked joints are welded bodies; the capsules
  are drawn between joint origins (massless, no contacts). The card beside this file lists what the
  benchmark perturbs; mjcf/README.md states the contract.
-->
<mujoco model="so101_new_calib">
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
    <geom class="visual" fromto="0 0 0 0.0388353 -8.97657e-09 0.0624" size="0.0136"/>
    <body name="shoulder_link" pos="0.0388353 -8.97657e-09 0.0624" euler="3.14159 4.18253e-17 -3.14159">
      <joint name="shoulder_pan" axis="0 0 1" range="-1.91986 1.91986"/>
      <geom class="visual" type="sphere" size="0.019" material="joint"/>
      <inertial pos="-0.0307604 -1.66727e-05 -0.0252713" mass="0.100006" fullinertia="8.3759e-05 8.10403e-05 2.39783e-05 7.55525e-08 -1.16342e-06 1.54663e-07"/>
      <geom class="visual" fromto="0 0 0 -0.0303992 -0.0182778 -0.0542" size="0.0136"/>
      <body name="upper_arm_link" pos="-0.0303992 -0.0182778 -0.0542" euler="-1.5708 -1.5708 0">
        <joint name="shoulder_lift" axis="0 0 1" range="-1.74533 1.74533"/>
        <geom class="visual" type="sphere" size="0.019" material="joint"/>
        <inertial pos="-0.0898471 -0.00838224 0.0184089" mass="0.103" fullinertia="4.08002e-05 0.000147318 0.000142487 -1.97819e-05 -4.03016e-08 8.97326e-09"/>
        <geom class="visual" fromto="0 0 0 -0.11257 -0.028 1.73763e-16" size="0.0136"/>
        <body name="lower_arm_link" pos="-0.11257 -0.028 1.73763e-16" euler="-3.63608e-16 8.74301e-16 1.5708">
          <joint name="elbow_flex" axis="0 0 1" range="-1.69 1.69"/>
          <geom class="visual" type="sphere" size="0.019" material="joint"/>
          <inertial pos="-0.0980701 0.00324376 0.0182831" mass="0.104" fullinertia="2.87438e-05 0.000159844 0.00014529 7.41152e-06 1.26409e-06 -4.90188e-08"/>
          <geom class="visual" fromto="0 0 0 -0.1349 0.0052 3.62355e-17" size="0.0136"/>
          <body name="wrist_link" pos="-0.1349 0.0052 3.62355e-17" euler="4.02456e-15 8.67362e-16 -1.5708">
            <joint name="wrist_flex" axis="0 0 1" range="-1.65806 1.65806"/>
            <geom class="visual" type="sphere" size="0.019" material="joint"/>
            <inertial pos="-0.000103312 -0.0386143 0.0281156" mass="0.079" fullinertia="3.68263e-05 2.5391e-05 2.1e-05 1.7893e-08 -5.28128e-08 3.6412e-06"/>
            <geom class="visual" fromto="0 0 0 5.55112e-17 -0.0611 0.0181" size="0.0136"/>
            <body name="gripper_link" pos="5.55112e-17 -0.0611 0.0181" euler="1.5708 0.0486795 3.14159">
              <joint name="wrist_roll" axis="0 0 1" range="-2.74385 2.84121"/>
              <geom class="visual" type="sphere" size="0.019" material="joint"/>
              <inertial pos="0.000213627 0.000245138 -0.025187" mass="0.087" fullinertia="2.75087e-05 4.33657e-05 3.45059e-05 -3.35241e-07 -5.7352e-06 -5.17847e-08"/>
              <geom class="visual" fromto="0 0 0 -0.0079 -0.000218121 -0.0981274" size="0.0136"/>
              <geom class="visual" fromto="0 0 0 0.0202 0.0188 -0.0234" size="0.0136"/>
              <body name="gripper_frame_link" pos="-0.0079 -0.000218121 -0.0981274" euler="0 3.14159 0">
                <inertial pos="0 0 0" mass="1e-9" diaginertia="0 0 0"/>
              </body>
              <body name="moving_jaw_so101_v1_link" pos="0.0202 0.0188 -0.0234" euler="1.5708 -5.24284e-08 -1.41553e-15">
                <inertial pos="-0.00157495 -0.0300244 0.0192755" mass="0.012" fullinertia="6.61427e-06 1.89032e-06 5.28738e-06 -3.19807e-07 -5.90717e-09 -1.09945e-07"/>
              </body>
              <site name="flange" size="0.0136"/>
              <!-- Payload carrier: massless until a scenario's payload is picked up. -->
              <body name="payload">
                <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder_pan" joint="shoulder_pan" gear="1" ctrllimited="true" ctrlrange="-10 10"/>
    <motor name="shoulder_lift" joint="shoulder_lift" gear="1" ctrllimited="true" ctrlrange="-10 10"/>
    <motor name="elbow_flex" joint="elbow_flex" gear="1" ctrllimited="true" ctrlrange="-10 10"/>
    <motor name="wrist_flex" joint="wrist_flex" gear="1" ctrllimited="true" ctrlrange="-10 10"/>
    <motor name="wrist_roll" joint="wrist_roll" gear="1" ctrllimited="true" ctrlrange="-10 10"/>
  </actuator>
  <sensor>
    <jointpos name="shoulder_pan_pos" joint="shoulder_pan"/>
    <jointpos name="shoulder_lift_pos" joint="shoulder_lift"/>
    <jointpos name="elbow_flex_pos" joint="elbow_flex"/>
    <jointpos name="wrist_flex_pos" joint="wrist_flex"/>
    <jointpos name="wrist_roll_pos" joint="wrist_roll"/>
    <jointvel name="shoulder_pan_vel" joint="shoulder_pan"/>
    <jointvel name="shoulder_lift_vel" joint="shoulder_lift"/>
    <jointvel name="elbow_flex_vel" joint="elbow_flex"/>
    <jointvel name="wrist_flex_vel" joint="wrist_flex"/>
    <jointvel name="wrist_roll_vel" joint="wrist_roll"/>
    <framepos name="flange_pos" objtype="site" objname="flange"/>
  </sensor>
  <keyframe>
    <key name="home" qpos="0.0 0.0 0.0 0.0 0.0"/>
  </keyframe>
</mujoco>
