<!--
  xarm7 nohand: imported by `nlhinf import-robot` from menagerie:ufactory_xarm7/xarm7_nohand (MuJoCo Menagerie ufactory_xarm7/xarm7_nohand.xml).
  Every inertial number is the source's text; fixed and locked joints are welded bodies; the capsules
  are drawn between joint origins (massless, no contacts). The card beside this file lists what the
  benchmark perturbs; mjcf/README.md states the contract.
-->
<mujoco model="xarm7_nohand">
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
    <geom class="visual" fromto="0 0 0 0.0 0.0 0.12" size="0.0362"/>
    <body name="link_base" pos="0.0 0.0 0.12">
      <inertial pos="-0.021131 -0.0016302 0.056488" mass="0.88556" quat="0.6968430627071679 0.20176001815588043 0.10388000934790276 0.6803760612253436" diaginertia="0.00382023 0.00335282 0.00167725"/>
      <geom class="visual" fromto="0 0 0 0.0 0.0 0.267" size="0.0362"/>
      <body name="link1" pos="0.0 0.0 0.267">
        <joint name="joint1" axis="0.0 0.0 1.0" armature="0.1" range="-6.28319 6.28319" damping="10.0" frictionloss="1.0"/>
        <geom class="visual" type="sphere" size="0.0507" material="joint"/>
        <inertial pos="-0.0002 0.02905 -0.01233" mass="2.382" quat="0.9789528847848739 -0.20276897613567157 -0.004416169480251264 -0.02272639732528013" diaginertia="0.00569127 0.00533384 0.00293865"/>
        <body name="link2" pos="0.0 0.0 0.0" quat="0.7071067811865475 -0.7071067811865475 0.0 0.0">
          <joint name="joint2" axis="0.0 0.0 1.0" armature="0.1" range="-2.059 2.0944" damping="10.0" frictionloss="1.0"/>
          <geom class="visual" type="sphere" size="0.0507" material="joint"/>
          <inertial pos="0.00022 -0.12856 0.01735" mass="1.869" quat="0.501980284856461 0.8648304907614112 -0.007788414419655981 0.004832852742476887" diaginertia="0.00959898 0.00937717 0.00201315"/>
          <geom class="visual" fromto="0 0 0 0.0 -0.293 0.0" size="0.0362"/>
          <body name="link3" pos="0.0 -0.293 0.0" quat="0.7071067811865475 0.7071067811865475 0.0 0.0">
            <joint name="joint3" axis="0.0 0.0 1.0" armature="0.1" range="-6.28319 6.28319" damping="5.0" frictionloss="1.0"/>
            <geom class="visual" type="sphere" size="0.0507" material="joint"/>
            <inertial pos="0.0466 -0.02463 -0.00768" mass="1.6383" quat="0.9138187183532327 0.289774910688887 0.2814809132451681 -0.04164548716450364" diaginertia="0.00351721 0.00294089 0.00195868"/>
            <geom class="visual" fromto="0 0 0 0.0525 0.0 0.0" size="0.0362"/>
            <body name="link4" pos="0.0525 0.0 0.0" quat="0.7071067811865475 0.7071067811865475 0.0 0.0">
              <joint name="joint4" axis="0.0 0.0 1.0" armature="0.1" range="-0.19198 3.927" damping="5.0" frictionloss="1.0"/>
              <geom class="visual" type="sphere" size="0.0507" material="joint"/>
              <inertial pos="0.07047 -0.11575 0.012" mass="1.7269" quat="0.4221080613768382 0.8520261238892936 -0.12602501832473215 0.28283204112533733" diaginertia="0.00657137 0.00647948 0.00186763"/>
              <geom class="visual" fromto="0 0 0 0.0775 -0.3425 0.0" size="0.0362"/>
              <body name="link5" pos="0.0775 -0.3425 0.0" quat="0.7071067811865475 0.7071067811865475 0.0 0.0">
                <joint name="joint5" axis="0.0 0.0 1.0" armature="0.1" range="-6.28319 6.28319" damping="5.0" frictionloss="1.0"/>
                <geom class="visual" type="sphere" size="0.0507" material="joint"/>
                <inertial pos="-0.00032 0.01604 -0.026" mass="1.3203" quat="0.9993112317787488 -0.03044570706153165 0.0005770671338440859 0.021208204918999253" diaginertia="0.00534729 0.00499076 0.0013489"/>
                <body name="link6" pos="0.0 0.0 0.0" quat="0.7071067811865475 0.7071067811865475 0.0 0.0">
                  <joint name="joint6" axis="0.0 0.0 1.0" armature="0.1" range="-1.69297 3.14159" damping="2.0" frictionloss="1.0"/>
                  <geom class="visual" type="sphere" size="0.0507" material="joint"/>
                  <inertial pos="0.06469 0.03278 0.02141" mass="1.325" quat="-0.21767203435888033 0.7724191219240507 0.16258002566277133 0.5740690906150909" diaginertia="0.00245421 0.00221646 0.00107273"/>
                  <geom class="visual" fromto="0 0 0 0.076 0.097 0.0" size="0.0362"/>
                  <body name="link7" pos="0.076 0.097 0.0" quat="0.7071067811865475 -0.7071067811865475 0.0 0.0">
                    <joint name="joint7" axis="0.0 0.0 1.0" armature="0.1" range="-6.28319 6.28319" damping="2.0" frictionloss="1.0"/>
                    <geom class="visual" type="sphere" size="0.0507" material="joint"/>
                    <inertial pos="0.0 -0.00677 -0.01098" mass="0.17" quat="0.48761220368151137 0.5120882139054367 -0.5120882139054367 0.48761220368151137" diaginertia="0.000132176 9.3e-05 5.85236e-05"/>
                    <site name="flange" size="0.0362"/>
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
    <motor name="joint1" joint="joint1" gear="1" ctrllimited="true" ctrlrange="-50.0 50.0"/>
    <motor name="joint2" joint="joint2" gear="1" ctrllimited="true" ctrlrange="-50.0 50.0"/>
    <motor name="joint3" joint="joint3" gear="1" ctrllimited="true" ctrlrange="-30.0 30.0"/>
    <motor name="joint4" joint="joint4" gear="1" ctrllimited="true" ctrlrange="-30.0 30.0"/>
    <motor name="joint5" joint="joint5" gear="1" ctrllimited="true" ctrlrange="-30.0 30.0"/>
    <motor name="joint6" joint="joint6" gear="1" ctrllimited="true" ctrlrange="-20.0 20.0"/>
    <motor name="joint7" joint="joint7" gear="1" ctrllimited="true" ctrlrange="-20.0 20.0"/>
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
    <key name="home" qpos="0.0 -0.247 0.0 0.909 0.0 1.15644 0.0"/>
  </keyframe>
</mujoco>
