<mujoco model="scene_drop_rigid">
  <include file="pcfs_foot_rigid.xml"/>
  <statistic center="0 0 0.08" extent="0.4"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-20"/>
  </visual>
  <asset>
    <texture type="2d" name="groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
  </asset>
  <worldbody>
    <light pos="0 0 1.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" size="0 0 0.05" type="plane" material="groundplane" pos="0 0 -0.2" contype="0" conaffinity="0"/>
    <body name="ground" euler="0 0 0">
      <joint name="ground" type="slide" axis="0 0 1" stiffness="50000" damping="100" springref="3.924e-06" range="-0.15 0.05"/>
      <inertial pos="0 0 -0.01" mass="0.02" diaginertia="0.0003 0.0003 0.0003"/>
      <geom name="ground" type="box" size="0.3 0.3 0.01" pos="0 0 -0.01" rgba="0.5 0.55 0.5 1" contype="1" conaffinity="1" solref="0.001 1" solimp="0.95 0.99 0.001"/>
    </body>
  </worldbody>
  <keyframe>
    <key name="hang" mpos="0 0 0.15"/>
  </keyframe>
</mujoco>
