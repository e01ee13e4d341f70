<!-- Allegro Hand V3, right, 16 DoF: written for GraspDreamer Bench from the kinematic facts of the
     Wonik/SimLab URDF (see README.md); collision primitives as in that URDF, no meshes.
     Frame of base_link: +x palm side, +z along the fingers, +y towards the index finger. -->
<mujoco model="allegro">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="allegro">
      <joint damping="0.1" armature="0.001"/>
      <geom type="box" density="625" contype="1" conaffinity="0" group="0" condim="3"
            friction="1 0.005 0.0001" rgba="0.2 0.2 0.2 1"/>
      <site group="4" type="sphere" size="0.003" rgba="1 0.3 0.3 1"/>
      <default class="tip">
        <geom type="sphere" size="0.012" condim="4" rgba="0.9 0.9 0.9 1"/>
      </default>
    </default>
    <default class="position">
      <position kp="5" forcerange="-1 1"/>
    </default>
  </default>

  <worldbody>
    <body name="base_link" childclass="allegro">
      <geom name="base_link" size="0.0204 0.0565 0.0475" pos="-0.0093 0 -0.0475"/>
      <site name="palm" pos="0.0111 0 -0.0475" xyaxes="0 0 1 0 -1 0"/>
      <!-- index: joints 0.0-3.0 -->
      <body name="link_0.0" pos="0 0.0435 -0.001542" quat="0.999048222 -0.043619387 0 0">
        <joint name="joint_0.0" axis="0 0 1" range="-0.47 0.47"/>
        <geom name="link_0.0" size="0.0098 0.01375 0.0082" pos="0 0 0.0082"/>
        <body name="link_1.0" pos="0 0 0.0164">
          <joint name="joint_1.0" axis="0 1 0" range="-0.196 1.61"/>
          <geom name="link_1.0" size="0.0098 0.01375 0.027" pos="0 0 0.027"/>
          <body name="link_2.0" pos="0 0 0.054">
            <joint name="joint_2.0" axis="0 1 0" range="-0.174 1.709"/>
            <geom name="link_2.0" size="0.0098 0.01375 0.0192" pos="0 0 0.0192"/>
            <body name="link_3.0" pos="0 0 0.0384">
              <joint name="joint_3.0" axis="0 1 0" range="-0.227 1.618"/>
              <geom name="link_3.0" size="0.0098 0.01375 0.01335" pos="0 0 0.01335"/>
              <body name="link_3.0_tip" pos="0 0 0.0267">
                <geom name="link_3.0_tip" class="tip"/>
                <site name="tip_index" pos="0.012 0 0"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <!-- middle: joints 4.0-7.0 -->
      <body name="link_4.0" pos="0 0 0.0007">
        <joint name="joint_4.0" axis="0 0 1" range="-0.47 0.47"/>
        <geom name="link_4.0" size="0.0098 0.01375 0.0082" pos="0 0 0.0082"/>
        <body name="link_5.0" pos="0 0 0.0164">
          <joint name="joint_5.0" axis="0 1 0" range="-0.196 1.61"/>
          <geom name="link_5.0" size="0.0098 0.01375 0.027" pos="0 0 0.027"/>
          <body name="link_6.0" pos="0 0 0.054">
            <joint name="joint_6.0" axis="0 1 0" range="-0.174 1.709"/>
            <geom name="link_6.0" size="0.0098 0.01375 0.0192" pos="0 0 0.0192"/>
            <body name="link_7.0" pos="0 0 0.0384">
              <joint name="joint_7.0" axis="0 1 0" range="-0.227 1.618"/>
              <geom name="link_7.0" size="0.0098 0.01375 0.01335" pos="0 0 0.01335"/>
              <body name="link_7.0_tip" pos="0 0 0.0267">
                <geom name="link_7.0_tip" class="tip"/>
                <site name="tip_middle" pos="0.012 0 0"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <!-- ring: joints 8.0-11.0 -->
      <body name="link_8.0" pos="0 -0.0435 -0.001542" quat="0.999048222 0.043619387 0 0">
        <joint name="joint_8.0" axis="0 0 1" range="-0.47 0.47"/>
        <geom name="link_8.0" size="0.0098 0.01375 0.0082" pos="0 0 0.0082"/>
        <body name="link_9.0" pos="0 0 0.0164">
          <joint name="joint_9.0" axis="0 1 0" range="-0.196 1.61"/>
          <geom name="link_9.0" size="0.0098 0.01375 0.027" pos="0 0 0.027"/>
          <body name="link_10.0" pos="0 0 0.054">
            <joint name="joint_10.0" axis="0 1 0" range="-0.174 1.709"/>
            <geom name="link_10.0" size="0.0098 0.01375 0.0192" pos="0 0 0.0192"/>
            <body name="link_11.0" pos="0 0 0.0384">
              <joint name="joint_11.0" axis="0 1 0" range="-0.227 1.618"/>
              <geom name="link_11.0" size="0.0098 0.01375 0.01335" pos="0 0 0.01335"/>
              <body name="link_11.0_tip" pos="0 0 0.0267">
                <geom name="link_11.0_tip" class="tip"/>
                <site name="tip_ring" pos="0.012 0 0"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <!-- thumb: joints 12.0-15.0 -->
      <body name="link_12.0" pos="-0.0182 0.019333 -0.045987" quat="0.477714418 -0.521333804 -0.521333804 -0.477714417">
        <joint name="joint_12.0" axis="-1 0 0" range="0.263 1.396"/>
        <geom name="link_12.0" size="0.0179 0.017 0.02275" pos="-0.0179 0.009 0.0145"/>
        <body name="link_13.0" pos="-0.027 0.005 0.0399">
          <joint name="joint_13.0" axis="0 0 1" range="-0.105 1.163"/>
          <geom name="link_13.0" size="0.0098 0.01375 0.00885" pos="0 0 0.00885"/>
          <body name="link_14.0" pos="0 0 0.0177">
            <joint name="joint_14.0" axis="0 1 0" range="-0.189 1.644"/>
            <geom name="link_14.0" size="0.0098 0.01375 0.0257" pos="0 0 0.0257"/>
            <body name="link_15.0" pos="0 0 0.0514">
              <joint name="joint_15.0" axis="0 1 0" range="-0.162 1.719"/>
              <geom name="link_15.0" size="0.0098 0.01375 0.02115" pos="0 0 0.02115"/>
              <body name="link_15.0_tip" pos="0 0 0.0423">
                <geom name="link_15.0_tip" class="tip"/>
                <site name="tip_thumb" pos="0.012 0 0"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position class="position" name="joint_0.0" joint="joint_0.0" ctrlrange="-0.47 0.47"/>
    <position class="position" name="joint_1.0" joint="joint_1.0" ctrlrange="-0.196 1.61"/>
    <position class="position" name="joint_2.0" joint="joint_2.0" ctrlrange="-0.174 1.709"/>
    <position class="position" name="joint_3.0" joint="joint_3.0" ctrlrange="-0.227 1.618"/>
    <position class="position" name="joint_4.0" joint="joint_4.0" ctrlrange="-0.47 0.47"/>
    <position class="position" name="joint_5.0" joint="joint_5.0" ctrlrange="-0.196 1.61"/>
    <position class="position" name="joint_6.0" joint="joint_6.0" ctrlrange="-0.174 1.709"/>
    <position class="position" name="joint_7.0" joint="joint_7.0" ctrlrange="-0.227 1.618"/>
    <position class="position" name="joint_8.0" joint="joint_8.0" ctrlrange="-0.47 0.47"/>
    <position class="position" name="joint_9.0" joint="joint_9.0" ctrlrange="-0.196 1.61"/>
    <position class="position" name="joint_10.0" joint="joint_10.0" ctrlrange="-0.174 1.709"/>
    <position class="position" name="joint_11.0" joint="joint_11.0" ctrlrange="-0.227 1.618"/>
    <position class="position" name="joint_12.0" joint="joint_12.0" ctrlrange="0.263 1.396"/>
    <position class="position" name="joint_13.0" joint="joint_13.0" ctrlrange="-0.105 1.163"/>
    <position class="position" name="joint_14.0" joint="joint_14.0" ctrlrange="-0.189 1.644"/>
    <position class="position" name="joint_15.0" joint="joint_15.0" ctrlrange="-0.162 1.719"/>
  </actuator>
</mujoco>
