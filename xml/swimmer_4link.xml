<mujoco model="swimmer_4link">
  <compiler angle="radian"/>

  <option timestep="0.01" density="4000" viscosity="0.1" integrator="RK4"/>

  <default>
    <joint armature="0.1"/>
    <geom contype="0" conaffinity="0" condim="1" material="geom" rgba="0.8 0.6 0.4 1"/>
  </default>

  <asset>
    <texture type="skybox" colorspace="auto" builtin="gradient" rgb1="1 1 1" rgb2="0 0 0" width="100" height="600"/>
    <texture type="cube" colorspace="auto" name="texgeom" builtin="flat" mark="cross" rgb1="0.8 0.6 0.4" rgb2="0.8 0.6 0.4" markrgb="1 1 1" width="127" height="762"/>
    <texture type="2d" colorspace="auto" name="texplane" builtin="checker" rgb1="0 0 0" rgb2="0.8 0.8 0.8" width="100" height="100"/>
    <material name="MatPlane" texture="texplane" texrepeat="30 30" specular="1" shininess="1" reflectance="0.5"/>
    <material name="geom" texture="texgeom" texuniform="true"/>
  </asset>

  <worldbody>
    <geom name="floor" size="40 40 0.1" pos="0 0 -0.1" type="plane" condim="3" material="MatPlane" rgba="0.8 0.9 0.8 1"/>
    <light pos="0 0 1.3" dir="0 0 -1" type="directional" cutoff="100" exponent="1" diffuse="1 1 1" specular="0.1 0.1 0.1"/>
    <body name="torso">
      <joint name="slider1" pos="0 0 0" axis="1 0 0" type="slide"/>
      <joint name="slider2" pos="0 0 0" axis="0 1 0" type="slide"/>
      <joint name="free_body_rot" pos="0 0 0" axis="0 0 1"/>
      <geom size="0.1 0.5" pos="1 0 0" quat="0.707107 0 0.707107 0" type="capsule"/>
      <camera name="track" pos="0 -3 3" quat="0.92388 0.382683 0 0" mode="trackcom"/>
      <body name="mid" pos="0.5 0 0">
        <joint name="motor1_rot" pos="0 0 0" axis="0 0 1" limited="true" range="-1.74533 1.74533"/>
        <geom size="0.1 0.5" pos="-0.5 0 0" quat="0.707107 0 0.707107 0" type="capsule"/>
        <body name="back" pos="-1 0 0">
          <joint name="motor2_rot" pos="0 0 0" axis="0 0 1" limited="true" range="-1.74533 1.74533"/>
          <geom size="0.1 0.5" pos="-0.5 0 0" quat="0.707107 0 0.707107 0" type="capsule"/>
          <body name="back2" pos="-1 0 0">
            <joint name="motor3_rot" pos="0 0 0" axis="0 0 1" limited="true" range="-1.74533 1.74533"/>
            <geom name="back2" size="0.1 0.5" pos="-0.5 0 0" quat="0.707107 0 0.707107 0" type="capsule"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general joint="motor1_rot" ctrllimited="true" ctrlrange="-1 1" gear="150 0 0 0 0 0"/>
    <general joint="motor2_rot" ctrllimited="true" ctrlrange="-1 1" gear="150 0 0 0 0 0"/>
    <general name="motor3_rot" joint="motor3_rot" ctrllimited="true" ctrlrange="-1 1" gear="150 0 0 0 0 0"/>
  </actuator>
</mujoco>
