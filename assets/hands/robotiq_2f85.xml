<!-- Robotiq 2F-85, simplified, for GraspDreamer Bench: primitive geometry, body frames and pivot
     positions from the 2F-85 kinematics as modelled in MuJoCo Menagerie (see README.md).
     Each finger is a parallelogram: the link turns about the inner (spring-link) pivot by the driver
     angle and the follower turns back by the same angle (joint equality), so the pads translate
     without rotating, as the real fingers do until they meet an object. Root body "base" = Menagerie's
     "base" frame: +z approach, fingers at +y (right) and -y (left); the mounting face is at z = -0.0108.
     Control: one position actuator on the mean driver angle, ctrl in driver radians (0 open, 0.8 shut). -->
<mujoco model="robotiq_2f85">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="2f85">
      <joint axis="1 0 0" armature="0.001" damping="0.1"/>
      <geom type="box" contype="1" conaffinity="0" group="0" condim="3" friction="1 0.005 0.0001"
            rgba="0.15 0.15 0.15 1"/>
      <site group="4" type="sphere" size="0.003" rgba="1 0.3 0.3 1"/>
      <equality solref="0.005 1" solimp="0.95 0.99 0.001"/>
      <default class="driver">
        <joint range="0 0.8" damping="2"/>
      </default>
      <default class="follower">
        <joint range="-0.872664 0.872664" pos="0 -0.018 0.0065"/>
      </default>
      <default class="pad">
        <geom size="0.011 0.004 0.01875" pos="0 -0.0215 0.03227" mass="0.0035" condim="4"
              priority="1" solref="0.004 1" solimp="0.95 0.99 0.001"
              rgba="0.45 0.45 0.45 1"/>
      </default>
    </default>
    <default class="position">
      <position kp="100" forcerange="-5 5"/>
    </default>
  </default>

  <worldbody>
    <body name="base" childclass="2f85">
      <inertial pos="0 -2.70394e-05 0.0354675" mass="0.777441"
                diaginertia="0.000260285 0.000225381 0.000152708"/>
      <geom name="mount" type="cylinder" size="0.0375 0.0054" pos="0 0 -0.0054"/>
      <geom name="housing" size="0.02 0.04 0.03" pos="0 0 0.03"/>
      <site name="palm" pos="0 0 0.14388"/>
      <body name="right_link" pos="0 0.0132 0.0609">
        <joint name="right_driver_joint" class="driver"/>
        <geom name="right_link" size="0.011 0.006 0.02875" pos="0 0.0185 0.022" zaxis="0 0.037 0.044" mass="0.0452572"/>
        <body name="right_follower" pos="0 0.055 0.0375">
          <joint name="right_follower_joint" class="follower"/>
          <geom name="right_follower" size="0.011 0.005 0.021" pos="0 -0.0125 0.029" mass="0.0125222"/>
          <geom name="right_pad" class="pad"/>
          <site name="tip_right" pos="0 -0.0255 0.03227"/>
        </body>
      </body>
      <body name="left_link" pos="0 -0.0132 0.0609" quat="0 0 0 1">
        <joint name="left_driver_joint" class="driver"/>
        <geom name="left_link" size="0.011 0.006 0.02875" pos="0 0.0185 0.022" zaxis="0 0.037 0.044" mass="0.0452572"/>
        <body name="left_follower" pos="0 0.055 0.0375">
          <joint name="left_follower_joint" class="follower"/>
          <geom name="left_follower" size="0.011 0.005 0.021" pos="0 -0.0125 0.029" mass="0.0125222"/>
          <geom name="left_pad" class="pad"/>
          <site name="tip_left" pos="0 -0.0255 0.03227"/>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="split">
      <joint joint="right_driver_joint" coef="0.5"/>
      <joint joint="left_driver_joint" coef="0.5"/>
    </fixed>
  </tendon>

  <equality>
    <joint class="2f85" joint1="left_driver_joint" joint2="right_driver_joint" polycoef="0 1 0 0 0"/>
    <joint class="2f85" joint1="right_follower_joint" joint2="right_driver_joint" polycoef="0 -1 0 0 0"/>
    <joint class="2f85" joint1="left_follower_joint" joint2="left_driver_joint" polycoef="0 -1 0 0 0"/>
  </equality>

  <actuator>
    <position class="position" name="fingers" tendon="split" ctrlrange="0 0.8"/>
  </actuator>
</mujoco>
