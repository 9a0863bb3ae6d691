<mujoco model="pcfs_foot_2d">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.00025" integrator="implicitfast"/>
  <default>
    <default class="pcfs">
      <geom contype="0" conaffinity="0" group="2" rgba="0.3 0.35 0.4 1"/>
      <default class="foot_spring">
        <joint type="slide" axis="0 0 1" stiffness="5000" damping="0" range="-0.04 0.04"/>
      </default>
      <default class="ankle">
        <joint type="hinge" stiffness="5" damping="1" range="-0.4 0.4"/>
      </default>
      <default class="toe">
        <joint type="slide" axis="0 0 1" stiffness="20000" damping="30" armature="0" range="-0.02 0.02"/>
      </default>
      <default class="arm">
        <joint type="hinge" axis="0 1 0" stiffness="32" damping="0.008" range="-0.5 0.5"/>
      </default>
      <default class="contact">
        <geom type="sphere" size="0.008" contype="1" conaffinity="1" group="3" condim="3" friction="1 0.005 0.0001" solref="0.001 1" solimp="0.95 0.99 0.001" rgba="0.8 0.2 0.2 1"/>
        <site size="0.004" rgba="1 0.5 0 1" group="4"/>
      </default>
    </default>
  </default>
  <worldbody>
    <body name="carriage" mocap="true" pos="0 0 0.15">
      <geom class="pcfs" type="box" size="0.02 0.02 0.01" pos="0 0 0.01"/>
      <site name="spring_top" pos="0 0 0" size="0.004"/>
      <body name="sole" pos="0 0 -0.05">
        <site name="sole" pos="0 0 0" size="0.004"/>
        <geom class="pcfs" type="capsule" size="0.006" fromto="0 0 0.026 0 0 0.05" rgba="0.9 0.7 0.1 1"/>
        <joint name="foot_spring" class="foot_spring"/>
        <inertial pos="0 0 0.021" mass="0.32" diaginertia="0.000141333333 0.000659626667 0.000779626667"/>
        <geom class="pcfs" type="box" size="0.078 0.043 0.005" pos="0 0 0.021"/>
        <body name="arm_front" pos="0.03 0 0.008">
          <joint name="arm_front" class="arm"/>
          <inertial pos="0.04 0 0" mass="0.015" diaginertia="3.84e-07 3.84e-07 3.84e-07"/>
          <geom class="pcfs" type="capsule" size="0.004" fromto="0 0 0 0.04 0 0"/>
          <geom name="contact_front" class="contact" pos="0.04 0 0"/>
          <site name="contact_front" class="contact" pos="0.04 0 -0.008"/>
        </body>
        <body name="arm_rear" pos="-0.03 0 0.008">
          <joint name="arm_rear" class="arm"/>
          <inertial pos="-0.04 0 0" mass="0.015" diaginertia="3.84e-07 3.84e-07 3.84e-07"/>
          <geom class="pcfs" type="capsule" size="0.004" fromto="0 0 0 -0.04 0 0"/>
          <geom name="contact_rear" class="contact" pos="-0.04 0 0"/>
          <site name="contact_rear" class="contact" pos="-0.04 0 -0.008"/>
        </body>
      </body>
    </body>
  </worldbody>
  <sensor>
    <jointpos name="foot_spring" joint="foot_spring"/>
    <jointpos name="arm_front" joint="arm_front"/>
    <jointpos name="arm_rear" joint="arm_rear"/>
  </sensor>
</mujoco>
