<!--
  RM-10 six-joint industrial arm (Ortega et al. 2005, Section 7), geared.

  No public source gives the RM-10's kinematics or drivetrain; every number
  except the link masses (Table III) is a documented estimate for a 10 kg
  payload anthropomorphic arm of its size (see mjcf/README.md for each one and
  where it comes from). Kinematics follow standard Denavit-Hartenberg
  parameters: body i carries joint i at its origin, about its z axis, and its
  child sits at (a_i, 0, d_i) rotated by alpha_i about x.

    i      1      2      3      4      5      6
    d     0.60   0      0      0.65   0      0.10   m
    a     0.15   0.65   0.10   0      0      0      m
    alpha -90    0      -90    +90    -90    0      deg

  Drivetrain per joint: reflected rotor inertia J_m N^2 as armature, viscous
  damping and Coulomb friction (frictionloss) of the gear train, and the
  motor's torque limit at the joint as ctrlrange. rm10_gearless.toml removes
  the drivetrain through its card.
-->
<mujoco model="rm10">
  <compiler angle="radian" autolimits="true"/>

  <!-- timestep and integrator are overridden from the scenario file -->
  <option timestep="0.0005" integrator="RK4" gravity="0 0 -9.81">
    <flag contact="disable"/>
  </option>

  <default>
    <default class="rm10">
      <joint type="hinge" axis="0 0 1"/>
      <motor gear="1" ctrllimited="true"/>
      <default class="visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" density="0" material="body"/>
      </default>
      <!-- J_m N^2 (kg m^2), damping (N m s/rad), frictionloss (N m), range (rad), torque limit (N m) -->
      <default class="j1">
        <joint armature="8.64" damping="10" frictionloss="30" range="-2.96706 2.96706"/>
        <motor ctrlrange="-1000 1000"/>
      </default>
      <default class="j2">
        <joint armature="8.64" damping="15" frictionloss="40" range="-1.91986 1.91986"/>
        <motor ctrlrange="-2000 2000"/>
      </default>
      <default class="j3">
        <joint armature="4.0" damping="6" frictionloss="25" range="-2.61799 1.22173"/>
        <motor ctrlrange="-700 700"/>
      </default>
      <default class="j4">
        <joint armature="0.64" damping="2" frictionloss="8" range="-3.49066 3.49066"/>
        <motor ctrlrange="-200 200"/>
      </default>
      <default class="j5">
        <joint armature="0.64" damping="1.5" frictionloss="6" range="-2.09440 2.09440"/>
        <motor ctrlrange="-180 180"/>
      </default>
      <default class="j6">
        <joint armature="0.18" damping="1" frictionloss="4" range="-6.10865 6.10865"/>
        <motor ctrlrange="-80 80"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="body" rgba="0.92 0.55 0.12 1"/>
    <material name="dark" rgba="0.2 0.2 0.22 1"/>
  </asset>

  <worldbody>
    <light name="key" pos="1 -2 3" dir="-0.3 0.6 -0.8" directional="true"/>
    <geom name="base" class="visual" type="cylinder" pos="0 0 0.15" size="0.2 0.15" material="dark"/>
    <body name="link1" childclass="rm10">
      <joint name="waist" class="j1"/>
      <!-- inertials: mjcf/tools/rm10_inertials.py -->
      <inertial pos="0.05 0 0.3" mass="38.65" diaginertia="1.473 1.473 0.6261"/>
      <geom name="turret" class="visual" fromto="0 0 0.3 0 0 0.6" size="0.16"/>
      <geom name="shoulder_arm" class="visual" fromto="0 0 0.6 0.15 0 0.6" size="0.12"/>
      <body name="link2" pos="0.15 0 0.6" euler="-1.5707963267948966 0 0">
        <joint name="shoulder" class="j2"/>
        <inertial pos="0.3 0 0.1" mass="51.8" diaginertia="0.373 2.615 2.615"/>
        <geom name="upper_arm" class="visual" fromto="0 0 0.1 0.65 0 0.1" size="0.1"/>
        <body name="link3" pos="0.65 0 0">
          <joint name="elbow" class="j3"/>
          <inertial pos="0.1 0.12 0" mass="84.1" diaginertia="1.957 1.076 1.957"/>
          <geom name="elbow_housing" class="visual" fromto="0.1 -0.1 0 0.1 0.3 0" size="0.13"/>
          <body name="link4" pos="0.1 0 0" euler="-1.5707963267948966 0 0">
            <joint name="wrist_roll" class="j4"/>
            <inertial pos="0 0 0.35" mass="33.89" diaginertia="0.9229 0.9229 0.1373"/>
            <geom name="forearm" class="visual" fromto="0 0 0.3 0 0 0.6" size="0.08"/>
            <body name="link5" pos="0 0 0.65" euler="1.5707963267948966 0 0">
              <joint name="wrist_pitch" class="j5"/>
              <inertial pos="0 0.02 0" mass="7.36" diaginertia="0.02472 0.02472 0.01803"/>
              <geom name="wrist" class="visual" type="sphere" size="0.07" material="dark"/>
              <body name="link6" euler="-1.5707963267948966 0 0">
                <joint name="wrist_yaw" class="j6"/>
                <inertial pos="0 0 0.05" mass="5.0" diaginertia="0.008667 0.008667 0.009"/>
                <geom name="flange" class="visual" type="cylinder" fromto="0 0 0.03 0 0 0.1" size="0.06" material="dark"/>
                <site name="flange" pos="0 0 0.1" size="0.02"/>
                <!-- Payload carrier: massless until a scenario's payload is picked up (nlhinf.sim). -->
                <body name="payload" pos="0 0 0.1">
                  <inertial pos="0 0 0.05" mass="0" diaginertia="0 0 0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="waist" joint="waist" class="j1"/>
    <motor name="shoulder" joint="shoulder" class="j2"/>
    <motor name="elbow" joint="elbow" class="j3"/>
    <motor name="wrist_roll" joint="wrist_roll" class="j4"/>
    <motor name="wrist_pitch" joint="wrist_pitch" class="j5"/>
    <motor name="wrist_yaw" joint="wrist_yaw" class="j6"/>
  </actuator>

  <sensor>
    <jointpos name="waist_pos" joint="waist"/>
    <jointpos name="shoulder_pos" joint="shoulder"/>
    <jointpos name="elbow_pos" joint="elbow"/>
    <jointpos name="wrist_roll_pos" joint="wrist_roll"/>
    <jointpos name="wrist_pitch_pos" joint="wrist_pitch"/>
    <jointpos name="wrist_yaw_pos" joint="wrist_yaw"/>
    <jointvel name="waist_vel" joint="waist"/>
    <jointvel name="shoulder_vel" joint="shoulder"/>
    <jointvel name="elbow_vel" joint="elbow"/>
    <jointvel name="wrist_roll_vel" joint="wrist_roll"/>
    <jointvel name="wrist_pitch_vel" joint="wrist_pitch"/>
    <jointvel name="wrist_yaw_vel" joint="wrist_yaw"/>
    <framepos name="flange_pos" objtype="site" objname="flange"/>
  </sensor>

  <keyframe>
    <!-- upper arm 45 deg above the horizontal, forearm horizontal and forward -->
    <key name="home" qpos="0 -0.7853981633974483 -0.7853981633974483 0 0 0"/>
  </keyframe>
</mujoco>
