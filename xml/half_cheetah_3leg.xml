<mujoco model="cheetah_3leg">
  <compiler settotalmass="14" angle="radian"/>

  <option timestep="0.01"/>

  <size nstack="300000" nuser_geom="1"/>

  <default>
    <joint solimplimit="0 0.8 0.03" stiffness="8" limited="true" armature="0.1" damping="0.01"/>
    <geom conaffinity="0" friction="0.4 0.1 0.1" solimp="0 0.8 0.01" rgba="0.8 0.6 0.4 1"/>
    <general ctrllimited="true" ctrlrange="-1 1"/>
    <default class="main2"/>
  </default>

  <asset>
    <texture type="skybox" colorspace="auto" builtin="gradient" rgb1="1 1 1" rgb2="0 0 0" width="100" height="600"/>
    <texture type="cube" colorspace="auto" name="texgeom" builtin="flat" mark="cross" rgb1="0.8 0.6 0.4" rgb2="0.8 0.6 0.4" markrgb="1 1 1" width="127" height="762"/>
    <texture type="2d" colorspace="auto" name="texplane" builtin="checker" rgb1="0 0 0" rgb2="0.8 0.8 0.8" width="100" height="100"/>
    <material name="MatPlane" texture="texplane" texrepeat="60 60" specular="1" shininess="1" reflectance="0.5"/>
    <material name="geom" texture="texgeom" texuniform="true"/>
  </asset>

  <worldbody>
    <geom name="floor" size="40 40 40" type="plane" conaffinity="1" material="MatPlane" rgba="0.8 0.9 0.8 1"/>
    <light pos="0 0 1.3" dir="0 0 -1" type="directional" cutoff="100" exponent="1" diffuse="1 1 1" specular="0.1 0.1 0.1"/>
    <body name="torso" pos="0 0 0.7">
      <joint name="rootx" pos="0 0 0" axis="1 0 0" type="slide" stiffness="0" limited="false" armature="0" damping="0"/>
      <joint name="rootz" pos="0 0 0" axis="0 0 1" type="slide" stiffness="0" limited="false" armature="0" damping="0"/>
      <joint name="rooty" pos="0 0 0" axis="0 1 0" stiffness="0" limited="false" armature="0" damping="0"/>
      <geom name="torso" size="0.046 0.5" quat="0.707107 0 -0.707107 0" type="capsule"/>
      <geom name="head" size="0.046 0.15" pos="0.6 0 0.1" quat="0.90687 0 0.42141 0" type="capsule"/>
      <camera name="track" pos="0 -3 0.3" quat="0.707107 0.707107 0 0" mode="trackcom"/>
      <body name="bthigh" pos="-0.5 0.1 0">
        <joint name="bthigh" pos="0 0 0" axis="0 1 0" stiffness="240" range="-0.52 1.05" damping="6"/>
        <geom name="bthigh" size="0.046 0.145" pos="0.1 0 -0.13" quat="-0.32329 0 -0.9463 0" type="capsule"/>
        <body name="bshin" pos="0.16 0 -0.25">
          <joint name="bshin" pos="0 0 0" axis="0 1 0" stiffness="180" range="-0.785 0.785" damping="4.5"/>
          <geom name="bshin" size="0.046 0.15" pos="-0.14 0 -0.07" quat="0.52762 0 -0.849481 0" type="capsule" rgba="0.9 0.6 0.6 1"/>
          <body name="bfoot" pos="-0.28 0 -0.14">
            <joint name="bfoot" pos="0 0 0" axis="0 1 0" stiffness="120" range="-0.4 0.785" damping="3"/>
            <geom name="bfoot" size="0.046 0.094" pos="0.03 0 -0.097" quat="0.990901 0 -0.13459 0" type="capsule" rgba="0.9 0.6 0.6 1"/>
          </body>
        </body>
      </body>
      <body name="fthigh" pos="0.5 0 0">
        <joint name="fthigh" pos="0 0 0" axis="0 1 0" stiffness="180" range="-1 0.7" damping="4.5"/>
        <geom name="fthigh" size="0.046 0.133" pos="-0.07 0 -0.12" quat="0.96639 0 0.257081 0" type="capsule"/>
        <body name="fshin" pos="-0.14 0 -0.24">
          <joint name="fshin" pos="0 0 0" axis="0 1 0" stiffness="120" range="-1.2 0.87" damping="3"/>
          <geom name="fshin" size="0.046 0.106" pos="0.065 0 -0.09" quat="0.955336 0 -0.29552 0" type="capsule" rgba="0.9 0.6 0.6 1"/>
          <body name="ffoot" pos="0.13 0 -0.18">
            <joint name="ffoot" pos="0 0 0" axis="0 1 0" stiffness="60" range="-0.5 0.5" damping="1.5"/>
            <geom name="ffoot" size="0.046 0.07" pos="0.045 0 -0.07" quat="0.955336 0 -0.29552 0" type="capsule" rgba="0.9 0.6 0.6 1"/>
          </body>
        </body>
      </body>
      <body name="bthigh2" pos="-1 -0.1 0">
        <joint name="bthigh2" pos="0 0 0" axis="0 1 0" stiffness="240" range="-0.52 1.05" damping="6"/>
        <geom name="bthigh2" size="0.046 0.145" pos="0.1 0 -0.13" quat="-0.32329 0 -0.9463 0" type="capsule"/>
        <body name="bshin2" pos="0.16 0 -0.25">
          <joint name="bshin2" pos="0 0 0" axis="0 1 0" stiffness="180" range="-0.785 0.785" damping="4.5"/>
          <geom name="bshin2" size="0.046 0.15" pos="-0.14 0 -0.07" quat="0.52762 0 -0.849481 0" type="capsule" rgba="0.9 0.6 0.6 1"/>
          <body name="bfoot2" pos="-0.28 0 -0.14">
            <joint name="bfoot2" pos="0 0 0" axis="0 1 0" stiffness="120" range="-0.4 0.785" damping="3"/>
            <geom name="bfoot2" size="0.046 0.094" pos="0.03 0 -0.097" quat="0.990901 0 -0.13459 0" type="capsule" rgba="0.9 0.6 0.6 1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="bthigh" joint="bthigh" gear="120 0 0 0 0 0"/>
    <general name="bshin" joint="bshin" gear="90 0 0 0 0 0"/>
    <general name="bfoot" joint="bfoot" gear="60 0 0 0 0 0"/>
    <general name="bthigh2" joint="bthigh2" gear="120 0 0 0 0 0"/>
    <general name="bshin2" joint="bshin2" gear="90 0 0 0 0 0"/>
    <general name="bfoot2" joint="bfoot2" gear="60 0 0 0 0 0"/>
    <general name="fthigh" joint="fthigh" gear="120 0 0 0 0 0"/>
    <general name="fshin" joint="fshin" gear="60 0 0 0 0 0"/>
    <general name="ffoot" joint="ffoot" gear="30 0 0 0 0 0"/>
  </actuator>
</mujoco>
