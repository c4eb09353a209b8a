<!-- BallInCupSparse (mpq_envs.ball_in_cup): the DeepMind Control Suite's ball_in_cup.xml with the departures
     listed in that module's docstring. The env reads its heights, target and ball size from this model. -->
<mujoco model="ball in cup sparse">
  <option timestep="0.01" integrator="implicitfast"/>
  <default>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="5"/>
    <default class="cup">
      <joint type="slide" damping="3" stiffness="20"/>
      <geom type="capsule" size=".008" rgba=".8 .55 .3 1"/>
    </default>
  </default>
  <worldbody>
    <!-- What renders see, nothing the physics reads: the Suite's light, and a camera that keeps the cup's whole reach
         and the ball below it in frame. -->
    <light name="light" directional="true" diffuse=".6 .6 .6" specular=".3 .3 .3" pos="0 0 2" dir="0 0 -1"/>
    <camera name="side" pos="0 -1.25 .45" xyaxes="1 0 0 0 0 1"/>
    <geom name="ground" type="plane" size=".6 .2 10" rgba=".55 .6 .65 1"/>
    <body name="cup" pos="0 0 0.6" childclass="cup">
      <joint name="cup_x" axis="1 0 0"/>
      <joint name="cup_z" axis="0 0 1"/>
      <geom name="cup_part_0" fromto="-.05 0 0 -.05 0 -.075"/>
      <geom name="cup_part_1" fromto="-.05 0 -.075 -.025 0 -.1"/>
      <geom name="cup_part_2" fromto="-.025 0 -.1 .025 0 -.1"/>
      <geom name="cup_part_3" fromto=".025 0 -.1 .05 0 -.075"/>
      <geom name="cup_part_4" fromto=".05 0 -.075 .05 0 0"/>
      <site name="cup" pos="0 0 -.108" size=".005"/>
      <site name="target" type="box" pos="0 0 -0.05" size="0.05 .006 0.05"/>
    </body>
    <body name="ball" pos="0 0 0.2">
      <joint name="ball_x" type="slide" axis="1 0 0"/>
      <joint name="ball_z" type="slide" axis="0 0 1"/>
      <joint name="ball_roll" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="0.058" diaginertia="1.47e-5 1.47e-5 1.47e-5"/>
      <geom name="ball" type="sphere" size="0.025" rgba=".25 .45 .85 1"/>
      <site name="ball" size=".005"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="x" joint="cup_x"/>
    <motor name="z" joint="cup_z"/>
  </actuator>
  <tendon>
    <spatial name="string" limited="true" range="0 0.3" width="0.001" stiffness="0.05">
      <site site="ball"/>
      <site site="cup"/>
    </spatial>
  </tendon>
</mujoco>
