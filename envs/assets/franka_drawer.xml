<!-- FrankaDrawerOpen (mpq_envs.franka_drawer): gymnasium-robotics' Franka Panda (its kitchen_franka assets,
     included as franka_assets.xml and franka_chain.xml and given meshdir by build_model) and a drawer cabinet.
     build_model adds the velocity servos, gravity compensation and sensors. -->
<mujoco model="franka drawer open">
  <include file="franka_assets.xml"/>
  <compiler angle="radian"/>
  <option timestep="0.004" integrator="implicitfast"/>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="2 2 .1"/>
    <body name="robot" pos="0 0 0">
      <include file="franka_chain.xml"/>
    </body>
    <body name="cabinet" pos="0.82 0 0.785">
      <geom name="cabinet_bottom" type="box" size="0.2 0.25 0.01" pos="0 0 -0.1"/>
      <geom name="cabinet_top" type="box" size="0.2 0.25 0.01" pos="0 0 0.1"/>
      <geom name="cabinet_left" type="box" size="0.2 0.01 0.1" pos="0 0.25 0"/>
      <geom name="cabinet_right" type="box" size="0.2 0.01 0.1" pos="0 -0.25 0"/>
      <geom name="cabinet_back" type="box" size="0.01 0.25 0.1" pos="0.2 0 0"/>
      <body name="drawer">
        <joint name="drawer" type="slide" axis="-1 0 0" range="0 0.3" damping="0.1" frictionloss="0.1"/>
        <geom name="drawer_front" type="box" size="0.01 0.23 0.085" pos="-0.2 0 0" mass="1"/>
        <geom name="drawer_floor" type="box" size="0.18 0.23 0.005" pos="-0.01 0 -0.08" mass="0.5"/>
        <geom name="handle" type="capsule" fromto="-0.26 -0.08 0 -0.26 0.08 0" size="0.01" mass="0.1"/>
        <geom name="handle_left" type="capsule" fromto="-0.21 -0.08 0 -0.26 -0.08 0" size="0.008" mass="0.05"/>
        <geom name="handle_right" type="capsule" fromto="-0.21 0.08 0 -0.26 0.08 0" size="0.008" mass="0.05"/>
        <site name="handle" pos="-0.26 0 0" xyaxes="0 -1 0 0 0 -1" size="0.01"/>
      </body>
    </body>
  </worldbody>
</mujoco>
