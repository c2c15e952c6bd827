<!--
  ufactory_lite6: imported by `nlhinf import-robot` from menagerie:ufactory_lite6 (MuJoCo Menagerie ufactory_lite6/lite6.xml).
  Every inertial number is the source's text; fixed and locked joints are welded bodies; the capsules
  are drawn between joint origins (massless, no contacts). The card beside this file lists what the
  benchmark perturbs; mjcf/README.md states the contract.
-->
<mujoco model="ufactory_lite6">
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
    <body name="link_base" pos="0.0 0.0 0.0">
      <inertial pos="-0.00829545 3.26357e-05 0.0631195" mass="1.65394" quat="1.0 0.0 0.0 0.0" diaginertia="0.0 0.0 0.0"/>
      <geom class="visual" fromto="0 0 0 0.0 0.0 0.2435" size="0.0225"/>
      <body name="link1" pos="0.0 0.0 0.2435">
        <joint name="joint1" axis="0.0 0.0 1.0" armature="0.1" range="-6.28319 6.28319" damping="1.0"/>
        <geom class="visual" type="sphere" size="0.0315" material="joint"/>
        <inertial pos="-0.00036 0.04195 -0.0025" mass="1.411" quat="0.6080588653649192 0.7923488245598344 -0.043870690286246496 0.022871794935776558" diaginertia="0.00145276 0.00135275 0.000853355"/>
        <body name="link2" pos="0.0 0.0 0.0" quat="-0.5 0.5 0.5 0.5">
          <joint name="joint2" axis="0.0 0.0 1.0" armature="0.1" range="-2.61799 2.61799" damping="1.0"/>
          <geom class="visual" type="sphere" size="0.0315" material="joint"/>
          <inertial pos="0.179 0.0 0.0584" mass="1.34" quat="0.4175610032661622 0.5716190044712038 0.5695850044552939 0.41769300326719466" diaginertia="0.00560971 0.0052152 0.00122018"/>
          <geom class="visual" fromto="0 0 0 0.2002 0.0 0.0" size="0.0225"/>
          <body name="link3" pos="0.2002 0.0 0.0" quat="-2.59734103282963e-06 -0.7071052811795897 -0.7071082811807827 -2.5973510328336063e-06">
            <joint name="joint3" axis="0.0 0.0 1.0" armature="0.1" range="-0.061087 5.23599" damping="1.0"/>
            <geom class="visual" type="sphere" size="0.0315" material="joint"/>
            <inertial pos="0.072 -0.0357 -0.001" mass="0.953" quat="0.12825897839567474 0.6629628883285515 -0.16725597182690471 0.7183698789956326" diaginertia="0.0018521 0.00175546 0.000703807"/>
            <geom class="visual" fromto="0 0 0 0.087 -0.22761 0.0" size="0.0225"/>
            <body name="link4" pos="0.087 -0.22761 0.0" quat="0.7071052811843601 0.707108281185553 0.0 0.0">
              <joint name="joint4" axis="0.0 0.0 1.0" armature="0.1" range="-6.28319 6.28319" damping="1.0"/>
              <geom class="visual" type="sphere" size="0.0315" material="joint"/>
              <inertial pos="-0.002 -0.0285 -0.0813" mass="1.284" quat="0.9752477735094739 0.22108994865430084 0.002034979527398476 -0.002621779391120688" diaginertia="0.00370503 0.00349091 0.00109586"/>
              <body name="link5" pos="0.0 0.0 0.0" quat="0.7071067811865475 0.7071067811865475 0.0 0.0">
                <joint name="joint5" axis="0.0 0.0 1.0" armature="0.1" range="-2.1642 2.1642" damping="1.0"/>
                <geom class="visual" type="sphere" size="0.0315" material="joint"/>
                <inertial pos="0.0 0.01 0.0019" mass="0.804" quat="0.71423045382611 0.696388442489194 -0.053193333799348125 0.04569972903786886" diaginertia="0.000567553 0.000529266 0.000507681"/>
                <geom class="visual" fromto="0 0 0 0.0 0.0625 0.0" size="0.0225"/>
                <body name="link6" pos="0.0 0.0625 0.0" quat="0.7071067811865475 -0.7071067811865475 0.0 0.0">
                  <joint name="joint6" axis="0.0 0.0 1.0" armature="0.1" range="-6.28319 6.28319" damping="1.0"/>
                  <geom class="visual" type="sphere" size="0.0315" material="joint"/>
                  <inertial pos="0.0 -0.00194 -0.0102" mass="0.13" quat="-0.03760230167629692 0.7040570313866062 0.04468380199198763 0.7077380315507038" diaginertia="0.000148148 8.57757e-05 7.71412e-05"/>
                  <site name="flange" size="0.0225"/>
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
  </worldbody>
  <actuator>
    <motor name="joint1" joint="joint1" gear="1" ctrllimited="true" ctrlrange="-50.0 50.0"/>
    <motor name="joint2" joint="joint2" gear="1" ctrllimited="true" ctrlrange="-50.0 50.0"/>
    <motor name="joint3" joint="joint3" gear="1" ctrllimited="true" ctrlrange="-32.0 32.0"/>
    <motor name="joint4" joint="joint4" gear="1" ctrllimited="true" ctrlrange="-32.0 32.0"/>
    <motor name="joint5" joint="joint5" gear="1" ctrllimited="true" ctrlrange="-32.0 32.0"/>
    <motor name="joint6" joint="joint6" gear="1" ctrllimited="true" ctrlrange="-20.0 20.0"/>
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
    <key name="home" qpos="0.0 0.0 1.57 0.0 1.57 0.0"/>
  </keyframe>
</mujoco>
