<!--
  iiwa14: imported by `nlhinf import-robot` from menagerie:kuka_iiwa_14 (MuJoCo Menagerie kuka_iiwa_14/iiwa14.xml).
  Every inertial number is the source's text; fixed and locked joints are welded bodies; the capsules
  are drawn between joint origins (massless, no contacts). The card beside this file lists what the
  benchmark perturbs; mjcf/README.md states the contract.
-->
<mujoco model="iiwa14">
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
    <body name="base" pos="0.0 0.0 0.0">
      <inertial pos="-0.1 0.0 0.07" mass="5.0" quat="1.0 0.0 0.0 0.0" diaginertia="0.05 0.06 0.03"/>
      <geom class="visual" fromto="0 0 0 0.0 0.0 0.1575" size="0.0378"/>
      <body name="link1" pos="0.0 0.0 0.1575">
        <joint name="joint1" axis="0.0 0.0 1.0" range="-2.96706 2.96706"/>
        <geom class="visual" type="sphere" size="0.053" material="joint"/>
        <inertial pos="0.0 -0.03 0.12" mass="5.76" quat="1.0 0.0 0.0 0.0" diaginertia="0.0333 0.033 0.0123"/>
        <geom class="visual" fromto="0 0 0 0.0 0.0 0.2025" size="0.0378"/>
        <body name="link2" pos="0.0 0.0 0.2025" quat="0.0 0.0 0.7071067811865475 0.7071067811865475">
          <joint name="joint2" axis="0.0 0.0 1.0" range="-2.0944 2.0944"/>
          <geom class="visual" type="sphere" size="0.053" material="joint"/>
          <inertial pos="0.0003 0.059 0.042" mass="6.35" quat="0.0 0.0 0.7071067811865475 0.7071067811865475" diaginertia="0.0305 0.0304 0.011"/>
          <geom class="visual" fromto="0 0 0 0.0 0.2045 0.0" size="0.0378"/>
          <body name="link3" pos="0.0 0.2045 0.0" quat="0.0 0.0 0.7071067811865475 0.7071067811865475">
            <joint name="joint3" axis="0.0 0.0 1.0" range="-2.96706 2.96706"/>
            <geom class="visual" type="sphere" size="0.053" material="joint"/>
            <inertial pos="0.0 0.03 0.13" mass="3.5" quat="1.0 0.0 0.0 0.0" diaginertia="0.025 0.0238 0.0076"/>
            <geom class="visual" fromto="0 0 0 0.0 0.0 0.2155" size="0.0378"/>
            <body name="link4" pos="0.0 0.0 0.2155" quat="0.7071067811865475 0.7071067811865475 0.0 0.0">
              <joint name="joint4" axis="0.0 0.0 1.0" range="-2.0944 2.0944"/>
              <geom class="visual" type="sphere" size="0.053" material="joint"/>
              <inertial pos="0.0 0.067 0.034" mass="3.5" quat="0.7071067811865475 0.7071067811865475 0.0 0.0" diaginertia="0.017 0.0164 0.006"/>
              <geom class="visual" fromto="0 0 0 0.0 0.1845 0.0" size="0.0378"/>
              <body name="link5" pos="0.0 0.1845 0.0" quat="0.0 0.0 0.7071067811865475 0.7071067811865475">
                <joint name="joint5" axis="0.0 0.0 1.0" range="-2.96706 2.96706"/>
                <geom class="visual" type="sphere" size="0.053" material="joint"/>
                <inertial pos="0.0001 0.021 0.076" mass="3.5" quat="1.0 0.0 0.0 0.0" diaginertia="0.01 0.0087 0.00449"/>
                <geom class="visual" fromto="0 0 0 0.0 0.0 0.2155" size="0.0378"/>
                <body name="link6" pos="0.0 0.0 0.2155" quat="0.7071067811865475 0.7071067811865475 0.0 0.0">
                  <joint name="joint6" axis="0.0 0.0 1.0" range="-2.0944 2.0944"/>
                  <geom class="visual" type="sphere" size="0.053" material="joint"/>
                  <inertial pos="0.0 0.0006 0.0004" mass="1.8" quat="0.7071067811865475 0.7071067811865475 0.0 0.0" diaginertia="0.0049 0.0047 0.0036"/>
                  <geom class="visual" fromto="0 0 0 0.0 0.081 0.0" size="0.0378"/>
                  <body name="link7" pos="0.0 0.081 0.0" quat="0.0 0.0 0.7071067811865475 0.7071067811865475">
                    <joint name="joint7" axis="0.0 0.0 1.0" range="-3.05433 3.05433"/>
                    <geom class="visual" type="sphere" size="0.053" material="joint"/>
                    <inertial pos="0.0 0.0 0.02" mass="1.2" quat="1.0 0.0 0.0 0.0" diaginertia="0.001 0.001 0.001"/>
                    <site name="flange" size="0.0378"/>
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
    </body>
  </worldbody>
  <actuator>
    <motor name="joint1" joint="joint1" gear="1" ctrllimited="true" ctrlrange="-320.0 320.0"/>
    <motor name="joint2" joint="joint2" gear="1" ctrllimited="true" ctrlrange="-320.0 320.0"/>
    <motor name="joint3" joint="joint3" gear="1" ctrllimited="true" ctrlrange="-176.0 176.0"/>
    <motor name="joint4" joint="joint4" gear="1" ctrllimited="true" ctrlrange="-176.0 176.0"/>
    <motor name="joint5" joint="joint5" gear="1" ctrllimited="true" ctrlrange="-110.0 110.0"/>
    <motor name="joint6" joint="joint6" gear="1" ctrllimited="true" ctrlrange="-40.0 40.0"/>
    <motor name="joint7" joint="joint7" gear="1" ctrllimited="true" ctrlrange="-40.0 40.0"/>
  </actuator>
  <sensor>
    <jointpos name="joint1_pos" joint="joint1"/>
    <jointpos name="joint2_pos" joint="joint2"/>
    <jointpos name="joint3_pos" joint="joint3"/>
    <jointpos name="joint4_pos" joint="joint4"/>
    <jointpos name="joint5_pos" joint="joint5"/>
    <jointpos name="joint6_pos" joint="joint6"/>
    <jointpos name="joint7_pos" joint="joint7"/>
    <jointvel name="joint1_vel" joint="joint1"/>
    <jointvel name="joint2_vel" joint="joint2"/>
    <jointvel name="joint3_vel" joint="joint3"/>
    <jointvel name="joint4_vel" joint="joint4"/>
    <jointvel name="joint5_vel" joint="joint5"/>
    <jointvel name="joint6_vel" joint="joint6"/>
    <jointvel name="joint7_vel" joint="joint7"/>
    <framepos name="flange_pos" objtype="site" objname="flange"/>
  </sensor>
  <keyframe>
    <key name="home" qpos="0.0 0.785398 0.0 -1.5708 0.0 0.0 0.0"/>
  </keyframe>
</mujoco>
