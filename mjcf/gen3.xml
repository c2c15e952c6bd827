<!--
  gen3: imported by `nlhinf import-robot` from menagerie:kinova_gen3 (MuJoCo Menagerie kinova_gen3/gen3.xml).
  Every inertial number is the source's text; fixed and locked joints are welded bodies; the capsules
  are drawn between joint origins (massless, no contacts). The card beside this file lists what the
  benchmark perturbs; mjcf/README.md states the contract.
-->
<mujoco model="gen3">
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
      <inertial pos="-0.000648 -0.000166 0.084487" mass="1.697" quat="0.9992937366520179 0.0013961796320590481 -0.011838696880099597 0.035635990608701054" diaginertia="0.00462407 0.00449437 0.00207755"/>
      <geom class="visual" fromto="0 0 0 0.0 0.0 0.15643" size="0.0338"/>
      <body name="shoulder_link" pos="0.0 0.0 0.15643" quat="0.0 1.0 0.0 0.0">
        <joint name="joint_1" axis="0.0 0.0 1.0"/>
        <geom class="visual" type="sphere" size="0.0473" material="joint"/>
        <inertial pos="-2.3e-05 -0.010364 -0.07336" mass="1.3773" quat="0.7070507380750399 0.04512458328372486 -0.04535438319859613 0.7042627391078463" diaginertia="0.00488868 0.00457 0.00135132"/>
        <geom class="visual" fromto="0 0 0 0.0 0.005375 -0.12838" size="0.0338"/>
        <body name="half_arm_1_link" pos="0.0 0.005375 -0.12838" quat="0.7071067811865475 0.7071067811865475 0.0 0.0">
          <joint name="joint_2" axis="0.0 0.0 1.0" range="-2.24 2.24"/>
          <geom class="visual" type="sphere" size="0.0473" material="joint"/>
          <inertial pos="-4.4e-05 -0.09958 -0.013278" mass="1.1636" quat="0.48234803764726575 0.516286040296127 -0.5168620403410837 0.48336603772672065" diaginertia="0.0113017 0.011088 0.00102532"/>
          <geom class="visual" fromto="0 0 0 0.0 -0.21038 -0.006375" size="0.0338"/>
          <body name="half_arm_2_link" pos="0.0 -0.21038 -0.006375" quat="0.7071067811865475 -0.7071067811865475 0.0 0.0">
            <joint name="joint_3" axis="0.0 0.0 1.0"/>
            <geom class="visual" type="sphere" size="0.0473" material="joint"/>
            <inertial pos="-4.4e-05 -0.006641 -0.117892" mass="1.1636" quat="0.7061437973926575 0.021372193867873063 -0.02091279399968444 0.7074367970216691" diaginertia="0.0111633 0.010932 0.00100671"/>
            <geom class="visual" fromto="0 0 0 0.0 0.006375 -0.21038" size="0.0338"/>
            <body name="forearm_link" pos="0.0 0.006375 -0.21038" quat="0.7071067811865475 0.7071067811865475 0.0 0.0">
              <joint name="joint_4" axis="0.0 0.0 1.0" range="-2.57 2.57"/>
              <geom class="visual" type="sphere" size="0.0473" material="joint"/>
              <inertial pos="-1.8e-05 -0.075478 -0.015006" mass="0.9302" quat="0.4836781436255858 0.5159611532118494 -0.515859153181561 0.4834551435593672" diaginertia="0.00834839 0.008147 0.000598606"/>
              <geom class="visual" fromto="0 0 0 0.0 -0.20843 -0.006375" size="0.0338"/>
              <body name="spherical_wrist_1_link" pos="0.0 -0.20843 -0.006375" quat="0.7071067811865475 -0.7071067811865475 0.0 0.0">
                <joint name="joint_5" axis="0.0 0.0 1.0"/>
                <geom class="visual" type="sphere" size="0.0473" material="joint"/>
                <inertial pos="1e-06 -0.009432 -0.063883" mass="0.6781" quat="0.7035584863950276 0.07074924891147437 -0.07074924891147437 0.7035584863950276" diaginertia="0.00165901 0.001596 0.000346988"/>
                <geom class="visual" fromto="0 0 0 0.0 0.00017505 -0.10593" size="0.0338"/>
                <body name="spherical_wrist_2_link" pos="0.0 0.00017505 -0.10593" quat="0.7071067811865475 0.7071067811865475 0.0 0.0">
                  <joint name="joint_6" axis="0.0 0.0 1.0" range="-2.09 2.09"/>
                  <geom class="visual" type="sphere" size="0.0473" material="joint"/>
                  <inertial pos="1e-06 -0.045483 -0.00965" mass="0.6781" quat="0.444259972348816 0.5501209657599221 -0.5501209657599221 0.444259972348816" diaginertia="0.00170087 0.001641 0.00035013"/>
                  <geom class="visual" fromto="0 0 0 0.0 -0.10593 -0.00017505" size="0.0338"/>
                  <body name="bracelet_link" pos="0.0 -0.10593 -0.00017505" quat="0.7071067811865475 -0.7071067811865475 0.0 0.0">
                    <joint name="joint_7" axis="0.0 0.0 1.0"/>
                    <geom class="visual" type="sphere" size="0.0473" material="joint"/>
                    <inertial pos="0.000281 0.011402 -0.029798" mass="0.5" quat="0.3943579228290915 0.5967788832178437 -0.5772928870310091 0.39378892294043766" diaginertia="0.000657336 0.000587019 0.000320645"/>
                    <site name="flange" size="0.0338"/>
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
    <motor name="joint_1" joint="joint_1" gear="1" ctrllimited="true" ctrlrange="-105.0 105.0"/>
    <motor name="joint_2" joint="joint_2" gear="1" ctrllimited="true" ctrlrange="-105.0 105.0"/>
    <motor name="joint_3" joint="joint_3" gear="1" ctrllimited="true" ctrlrange="-105.0 105.0"/>
    <motor name="joint_4" joint="joint_4" gear="1" ctrllimited="true" ctrlrange="-105.0 105.0"/>
    <motor name="joint_5" joint="joint_5" gear="1" ctrllimited="true" ctrlrange="-52.0 52.0"/>
    <motor name="joint_6" joint="joint_6" gear="1" ctrllimited="true" ctrlrange="-52.0 52.0"/>
    <motor name="joint_7" joint="joint_7" gear="1" ctrllimited="true" ctrlrange="-52.0 52.0"/>
  </actuator>
  <sensor>
    <jointpos name="joint_1_pos" joint="joint_1"/>
    <jointpos name="joint_2_pos" joint="joint_2"/>
    <jointpos name="joint_3_pos" joint="joint_3"/>
    <jointpos name="joint_4_pos" joint="joint_4"/>
    <jointpos name="joint_5_pos" joint="joint_5"/>
    <jointpos name="joint_6_pos" joint="joint_6"/>
    <jointpos name="joint_7_pos" joint="joint_7"/>
    <jointvel name="joint_1_vel" joint="joint_1"/>
    <jointvel name="joint_2_vel" joint="joint_2"/>
    <jointvel name="joint_3_vel" joint="joint_3"/>
    <jointvel name="joint_4_vel" joint="joint_4"/>
    <jointvel name="joint_5_vel" joint="joint_5"/>
    <jointvel name="joint_6_vel" joint="joint_6"/>
    <jointvel name="joint_7_vel" joint="joint_7"/>
    <framepos name="flange_pos" objtype="site" objname="flange"/>
  </sensor>
  <keyframe>
    <key name="home" qpos="0.0 0.26179939 3.14159265 -2.26892803 0.0 0.95993109 1.57079633"/>
  </keyframe>
</mujoco>
