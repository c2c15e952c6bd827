<!--
  Two-link planar arm of Ortega et al. (2005), Section 6, Table I.

  The arm moves in the vertical x-z plane under gravity (-z). Both hinges
  turn about -y, so that a positive angle lifts the arm from the horizontal:
  q1 is link 1's angle from the +x axis, q2 is link 2's angle relative to
  link 1. With this convention MuJoCo's M(q), C(q, qd) qd and G(q) are the
  paper's closed forms (checked in tests/model/test_dynamics.py).

  Every number is Table I's nominal value (see mjcf/README.md). Only the
  inertia about the joint axis (the y component of diaginertia) enters planar
  motion; the other two components only keep the tensor physical.
-->
<mujoco model="two_link">
  <compiler angle="radian" autolimits="true"/>

  <!-- timestep and integrator are overridden from the scenario file -->
  <option timestep="0.00025" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="two_link">
      <joint type="hinge" axis="0 -1 0" damping="0" armature="0" frictionloss="0" limited="false"/>
      <motor ctrllimited="false" gear="1"/>
      <default class="visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" size="0.04" density="0"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="link1" rgba="0.20 0.45 0.75 1"/>
    <material name="link2" rgba="0.85 0.45 0.15 1"/>
    <material name="joint" rgba="0.15 0.15 0.15 1"/>
  </asset>

  <worldbody>
    <light name="key" pos="0.5 -3 3" dir="0 1 -1" directional="true"/>
    <geom name="base" class="visual" type="cylinder" fromto="0 -0.06 0 0 0.06 0" size="0.07" material="joint"/>
    <body name="link1" childclass="two_link">
      <joint name="shoulder"/>
      <inertial pos="0.5 0 0" mass="3" diaginertia="0.001 0.2536 0.2536"/>
      <geom name="link1" class="visual" fromto="0 0 0 1 0 0" material="link1"/>
      <body name="link2" pos="1 0 0">
        <joint name="elbow"/>
        <inertial pos="0.5 0 0" mass="3" diaginertia="0.001 0.2536 0.2536"/>
        <geom name="elbow" class="visual" type="cylinder" fromto="0 -0.05 0 0 0.05 0" size="0.055" material="joint"/>
        <geom name="link2" class="visual" fromto="0 0 0 1 0 0" material="link2"/>
        <site name="tip" pos="1 0 0" size="0.02"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="shoulder" joint="shoulder" class="two_link"/>
    <motor name="elbow" joint="elbow" class="two_link"/>
  </actuator>

  <sensor>
    <jointpos name="shoulder_pos" joint="shoulder"/>
    <jointpos name="elbow_pos" joint="elbow"/>
    <jointvel name="shoulder_vel" joint="shoulder"/>
    <jointvel name="elbow_vel" joint="elbow"/>
    <framepos name="tip_pos" objtype="site" objname="tip"/>
  </sensor>

  <keyframe>
    <key name="home" qpos="0 0"/>
  </keyframe>
</mujoco>
