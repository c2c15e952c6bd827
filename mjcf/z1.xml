<!--
  z1_description: imported by `nlhinf import-robot` from z1.urdf.
  Every inertial number is the source's text; fixed and locked joints are welded bodies; the capsules
  are drawn between joint origins (massless, no contacts). The card beside this file lists what the
  benchmark perturbs; mjcf/README.md states the contract.
-->
<mujoco model="z1_description">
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
    <body name="link00" pos="0 0 0">
      <inertial pos="-0.00334984 -0.00013615 0.02495843" mass="0.47247481" fullinertia="0.00037937 0.00041521 0.00053066 -3.5e-07 -1.037e-05 -9.9e-07"/>
      <geom class="visual" fromto="0 0 0 0.0 0.0 0.0585" size="0.0269"/>
      <body name="link01" pos="0 0 0.0585">
        <joint name="joint1" axis="0 0 1" range="-2.6179938779914944 2.6179938779914944" damping="1.0" frictionloss="1.0"/>
        <geom class="visual" type="sphere" size="0.0377" material="joint"/>
        <inertial pos="2.47e-06 -0.00025198 0.02317169" mass="0.67332551" fullinertia="0.00128328 0.00071931 0.00083936 -6e-08 -4e-07 5e-07"/>
        <geom class="visual" fromto="0 0 0 0.0 0.0 0.045" size="0.0269"/>
        <body name="link02" pos="0 0 0.045">
          <joint name="joint2" axis="0 1 0" range="0.0 2.9670597283903604" damping="2.0" frictionloss="2.0"/>
          <geom class="visual" type="sphere" size="0.0377" material="joint"/>
          <inertial pos="-0.11012601 0.00240029 0.00158266" mass="1.19132258" fullinertia="0.00102138 0.02429457 0.02466114 0.00062358 5.13e-06 -2.1e-06"/>
          <geom class="visual" fromto="0 0 0 -0.35 0.0 0.0" size="0.0269"/>
          <body name="link03" pos="-0.35 0 0">
            <joint name="joint3" axis="0 1 0" range="-2.8797932657906435 0.0" damping="1.0" frictionloss="1.0"/>
            <geom class="visual" type="sphere" size="0.0377" material="joint"/>
            <inertial pos="0.10609208 -0.00541815 0.03476383" mass="0.83940874" fullinertia="0.00108061 0.00954238 0.00886621 -8.669e-05 -0.00208102 -1.332e-05"/>
            <geom class="visual" fromto="0 0 0 0.218 0.0 0.057" size="0.0269"/>
            <body name="link04" pos="0.218 0 0.057">
              <joint name="joint4" axis="0 1 0" range="-1.5184364492350666 1.5184364492350666" damping="1.0" frictionloss="1.0"/>
              <geom class="visual" type="sphere" size="0.0377" material="joint"/>
              <inertial pos="0.04366681 0.00364738 -0.00170192" mass="0.56404563" fullinertia="0.00031576 0.00092996 0.00097912 8.13e-05 4.091e-05 -5.96e-06"/>
              <geom class="visual" fromto="0 0 0 0.07 0.0 0.0" size="0.0269"/>
              <body name="link05" pos="0.07 0.0 0.0">
                <joint name="joint5" axis="0 0 1" range="-1.3439035240356338 1.3439035240356338" damping="1.0" frictionloss="1.0"/>
                <geom class="visual" type="sphere" size="0.0377" material="joint"/>
                <inertial pos="0.03121533 0.0 0.00646316" mass="0.38938492" fullinertia="0.00017605 0.00055896 0.0005386 4e-07 5.689e-05 -1.3e-07"/>
                <geom class="visual" fromto="0 0 0 0.0492 0.0 0.0" size="0.0269"/>
                <body name="link06" pos="0.0492 0.0 0.0">
                  <joint name="joint6" axis="1 0 0" range="-2.792526803190927 2.792526803190927" damping="1.0" frictionloss="1.0"/>
                  <geom class="visual" type="sphere" size="0.0377" material="joint"/>
                  <inertial pos="0.0241569 -0.00017355 -0.00143876" mass="0.28875807" fullinertia="0.00018328 0.0001475 0.0001468 1.22e-06 5.4e-07 8e-08"/>
                  <geom class="visual" fromto="0 0 0 0.051 0.0 0.0" size="0.0269"/>
                  <body name="gripperStator" pos="0.051 0.0 0.0">
                    <inertial pos="0.04764427 -0.00035819 -0.00249162" mass="0.52603655" fullinertia="0.00038683 0.00068614 0.00066293 -0.00000359 0.00007662 0.00000209"/>
                    <geom class="visual" fromto="0 0 0 0.049 0.0 0.0" size="0.0269"/>
                    <body name="gripperMover" pos="0.049 0.0 0">
                      <inertial pos="0.01320633 0.00476708 0.00380534" mass="0.27621302" fullinertia="0.00017716 0.00026787 0.00035728 0.00001683 -0.00001786 0.00000262"/>
                      <site name="flange" size="0.0269"/>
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
    </body>
  </worldbody>
  <actuator>
    <motor name="joint1" joint="joint1" gear="1" ctrllimited="true" ctrlrange="-30.0 30.0"/>
    <motor name="joint2" joint="joint2" gear="1" ctrllimited="true" ctrlrange="-60.0 60.0"/>
    <motor name="joint3" joint="joint3" gear="1" ctrllimited="true" ctrlrange="-30.0 30.0"/>
    <motor name="joint4" joint="joint4" gear="1" ctrllimited="true" ctrlrange="-30.0 30.0"/>
    <motor name="joint5" joint="joint5" gear="1" ctrllimited="true" ctrlrange="-30.0 30.0"/>
    <motor name="joint6" joint="joint6" gear="1" ctrllimited="true" ctrlrange="-30.0 30.0"/>
  </actuator>
  <sensor>
    <jointpos name="joint1_pos" joint="joint1"/>
    <jointpos name="joint2_pos" joint="joint2"/>
    <jointpos name="joint3_pos" joint="joint3"/>
    <jointpos name="joint4_pos" joint="joint4"/>
    <jointpos name="joint5_pos" joint="joint5"/>
    <jointpos name="joint6_pos" joint="joint6"/>
    <jointvel name="joint1_vel" joint="joint1"/>
    <jointvel name="joint2_vel" joint="joint2"/>
    <jointvel name="joint3_vel" joint="joint3"/>
    <jointvel name="joint4_vel" joint="joint4"/>
    <jointvel name="joint5_vel" joint="joint5"/>
    <jointvel name="joint6_vel" joint="joint6"/>
    <framepos name="flange_pos" objtype="site" objname="flange"/>
  </sensor>
  <keyframe>
    <key name="home" qpos="0.0 0.296706 -0.287979 0.0 0.0 0.0"/>
  </keyframe>
</mujoco>
