<!--
  panda: imported by `nlhinf import-robot` from panda.urdf.
  Every inertial number is the source's text; fixed and locked joints are welded bodies; the capsules
  are drawn between joint origins (massless, no contacts). The card beside this file lists what the
  benchmark perturbs; mjcf/README.md states the contract.
-->
<mujoco model="panda">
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
    <geom class="visual" fromto="0 0 0 0.0 0.0 0.333" size="0.0396"/>
    <body name="panda_link1" pos="0 0 0.333">
      <joint name="panda_joint1" axis="0 0 1" range="-2.8973 2.8973" damping="0.003"/>
      <geom class="visual" type="sphere" size="0.0554" material="joint"/>
      <inertial pos="0.003875 0.002081 -0.04762" mass="4.970684" fullinertia="0.70337 0.70661 0.009117 -0.000139 0.006772 0.019169"/>
      <body name="panda_link2" pos="0 0 0" euler="-1.5707963267948966 0 0">
        <joint name="panda_joint2" axis="0 0 1" range="-1.7628 1.7628" damping="0.003"/>
        <geom class="visual" type="sphere" size="0.0554" material="joint"/>
        <inertial pos="-0.003141 -0.02872 0.003495" mass="0.646926" fullinertia="0.007962 0.02811 0.025995 -0.003925 0.010254 0.000704"/>
        <geom class="visual" fromto="0 0 0 0.0 -0.316 0.0" size="0.0396"/>
        <body name="panda_link3" pos="0 -0.316 0" euler="1.5707963267948966 0 0">
          <joint name="panda_joint3" axis="0 0 1" range="-2.8973 2.8973" damping="0.003"/>
          <geom class="visual" type="sphere" size="0.0554" material="joint"/>
          <inertial pos="2.7518e-02 3.9252e-02 -6.6502e-02" mass="3.228604" fullinertia="0.037242 0.036155 0.01083 -0.004761 -0.011396 -0.012805"/>
          <geom class="visual" fromto="0 0 0 0.0825 0.0 0.0" size="0.0396"/>
          <body name="panda_link4" pos="0.0825 0 0" euler="1.5707963267948966 0 0">
            <joint name="panda_joint4" axis="0 0 1" range="-3.0718 -0.0698" damping="0.003"/>
            <geom class="visual" type="sphere" size="0.0554" material="joint"/>
            <inertial pos="-5.317e-02 1.04419e-01 2.7454e-02" mass="3.587895" fullinertia="0.025853 0.019552 0.028323 0.007796 -0.001332 0.008641"/>
            <geom class="visual" fromto="0 0 0 -0.0825 0.384 0.0" size="0.0396"/>
            <body name="panda_link5" pos="-0.0825 0.384 0" euler="-1.5707963267948966 0 0">
              <joint name="panda_joint5" axis="0 0 1" range="-2.8973 2.8973" damping="0.003"/>
              <geom class="visual" type="sphere" size="0.0554" material="joint"/>
              <inertial pos="-1.1953e-02 4.1065e-02 -3.8437e-02" mass="1.225946" fullinertia="0.035549 0.029474 0.008627 -0.002117 -0.004037 0.000229"/>
              <body name="panda_link6" pos="0 0 0" euler="1.5707963267948966 0 0">
                <joint name="panda_joint6" axis="0 0 1" range="-0.0175 3.7525" damping="0.003"/>
                <geom class="visual" type="sphere" size="0.0554" material="joint"/>
                <inertial pos="6.0149e-02 -1.4117e-02 -1.0517e-02" mass="1.666555" fullinertia="0.001964 0.004354 0.005433 0.000109 -0.001158 0.000341"/>
                <geom class="visual" fromto="0 0 0 0.088 0.0 0.0" size="0.0396"/>
                <body name="panda_link7" pos="0.088 0 0" euler="1.5707963267948966 0 0">
                  <joint name="panda_joint7" axis="0 0 1" range="-2.8973 2.8973" damping="0.003"/>
                  <geom class="visual" type="sphere" size="0.0554" material="joint"/>
                  <inertial pos="1.0517e-02 -4.252e-03 6.1597e-02" mass="0.735522" fullinertia="0.012516 0.010027 0.004815 -0.000428 -0.001196 -0.000741"/>
                  <geom class="visual" fromto="0 0 0 0.0 0.0 0.107" size="0.0396"/>
                  <body name="panda_link8" pos="0 0 0.107">
                    <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
                    <body name="panda_hand" pos="0 0 0" euler="0 0 -0.7853981633974483">
                      <inertial pos="-0.01 0 0.03" mass="0.73" diaginertia="0.001 0.0025 0.0017"/>
                      <geom class="visual" fromto="0 0 0 0.0 0.0 0.1034" size="0.0396"/>
                      <geom class="visual" fromto="0 0 0 0.0 0.0 0.0584" size="0.0396"/>
                      <geom class="visual" fromto="0 0 0 0.0 0.0 0.0584" size="0.0396"/>
                      <body name="panda_hand_tcp" pos="0 0 0.1034">
                        <inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/>
                      </body>
                      <body name="panda_leftfinger" pos="0 0 0.0584">
                        <inertial pos="0 0 0" mass="0.015" diaginertia="2.3749999999999997e-06 2.3749999999999997e-06 7.5e-07"/>
                      </body>
                      <body name="panda_rightfinger" pos="0 0 0.0584">
                        <inertial pos="0 0 0" mass="0.015" diaginertia="2.3749999999999997e-06 2.3749999999999997e-06 7.5e-07"/>
                      </body>
                      <site name="flange" size="0.0396"/>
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
    <motor name="panda_joint1" joint="panda_joint1" gear="1" ctrllimited="true" ctrlrange="-87.0 87.0"/>
    <motor name="panda_joint2" joint="panda_joint2" gear="1" ctrllimited="true" ctrlrange="-87.0 87.0"/>
    <motor name="panda_joint3" joint="panda_joint3" gear="1" ctrllimited="true" ctrlrange="-87.0 87.0"/>
    <motor name="panda_joint4" joint="panda_joint4" gear="1" ctrllimited="true" ctrlrange="-87.0 87.0"/>
    <motor name="panda_joint5" joint="panda_joint5" gear="1" ctrllimited="true" ctrlrange="-12.0 12.0"/>
    <motor name="panda_joint6" joint="panda_joint6" gear="1" ctrllimited="true" ctrlrange="-12.0 12.0"/>
    <motor name="panda_joint7" joint="panda_joint7" gear="1" ctrllimited="true" ctrlrange="-12.0 12.0"/>
  </actuator>
  <sensor>
    <jointpos name="panda_joint1_pos" joint="panda_joint1"/>
    <jointpos name="panda_joint2_pos" joint="panda_joint2"/>
    <jointpos name="panda_joint3_pos" joint="panda_joint3"/>
    <jointpos name="panda_joint4_pos" joint="panda_joint4"/>
    <jointpos name="panda_joint5_pos" joint="panda_joint5"/>
    <jointpos name="panda_joint6_pos" joint="panda_joint6"/>
    <jointpos name="panda_joint7_pos" joint="panda_joint7"/>
    <jointvel name="panda_joint1_vel" joint="panda_joint1"/>
    <jointvel name="panda_joint2_vel" joint="panda_joint2"/>
    <jointvel name="panda_joint3_vel" joint="panda_joint3"/>
    <jointvel name="panda_joint4_vel" joint="panda_joint4"/>
    <jointvel name="panda_joint5_vel" joint="panda_joint5"/>
    <jointvel name="panda_joint6_vel" joint="panda_joint6"/>
    <jointvel name="panda_joint7_vel" joint="panda_joint7"/>
    <framepos name="flange_pos" objtype="site" objname="flange"/>
  </sensor>
  <keyframe>
    <key name="home" qpos="0.0 0.0 0.0 -0.37 0.0 0.3595 0.0"/>
  </keyframe>
</mujoco>
