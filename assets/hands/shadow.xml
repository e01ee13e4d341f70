<!-- Shadow Hand, right, 22 DoF, for GraspDreamer Bench: kinematically identical to DexGraspNet's
     shadow_hand_wrist_free.xml (OpenAI ShadowHand lineage; see README.md), capsule/box collision
     primitives only. Frame of palm (the root body, = DexGraspNet robot0:palm): +z along the fingers,
     the palm faces -y, +x towards the index/thumb side. Names are DexGraspNet's without "robot0:".
     All 22 joints are independent (DexGraspNet ignores the OpenAI J1/J0 coupling tendons). -->
<mujoco model="shadow">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="shadow">
      <joint damping="0.1" armature="0.001"/>
      <geom type="capsule" contype="1" conaffinity="0" group="0" condim="3" friction="1 0.005 0.0001"
            rgba="0.4 0.5 0.6 1"/>
      <site group="4" type="sphere" size="0.003" rgba="1 0.3 0.3 1"/>
      <default class="distal">
        <geom condim="4"/>
      </default>
    </default>
    <default class="position">
      <position kp="5" forcerange="-1 1"/>
    </default>
  </default>

  <worldbody>
    <body name="palm" childclass="shadow">
      <inertial pos="0.006 0 0.036" mass="0.3" diaginertia="0.001 0.001 0.001"/>
      <geom name="C_palm0" type="box" size="0.032 0.0111 0.049" pos="0.011 0 0.038"/>
      <geom name="C_palm1" type="box" size="0.011 0.0111 0.025" pos="-0.032 0 0.014"/>
      <site name="palm" pos="0.011 -0.0111 0.038" xyaxes="0 0 1 -1 0 0"/>
      <body name="ffknuckle" pos="0.033 0 0.095">
        <inertial pos="0 0 0" mass="0.008" diaginertia="1e-05 1e-05 1e-05"/>
        <joint name="FFJ3" axis="0 1 0" range="-0.349 0.349"/>
        <body name="ffproximal">
          <inertial pos="0 0 0.023" mass="0.014" diaginertia="1e-05 1e-05 1e-05"/>
          <joint name="FFJ2" axis="1 0 0" range="0 1.571"/>
          <geom name="C_ffproximal" size="0.01 0.0225" pos="0 0 0.0225"/>
          <body name="ffmiddle" pos="0 0 0.045">
            <inertial pos="0 0 0.011" mass="0.012" diaginertia="1e-05 1e-05 1e-05"/>
            <joint name="FFJ1" axis="1 0 0" range="0 1.571"/>
            <geom name="C_ffmiddle" size="0.00805 0.0125" pos="0 0 0.0125"/>
            <body name="ffdistal" pos="0 0 0.025">
              <inertial pos="0 0 0.015" mass="0.01" diaginertia="1e-05 1e-05 1e-05"/>
              <joint name="FFJ0" axis="1 0 0" range="0 1.571"/>
              <geom name="C_ffdistal" class="distal" size="0.00705 0.012" pos="0 0 0.012"/>
              <site name="tip_index" pos="0 -0.00705 0.018"/>
            </body>
          </body>
        </body>
      </body>
      <body name="mfknuckle" pos="0.011 0 0.099">
        <inertial pos="0 0 0" mass="0.008" diaginertia="1e-05 1e-05 1e-05"/>
        <joint name="MFJ3" axis="0 1 0" range="-0.349 0.349"/>
        <body name="mfproximal">
          <inertial pos="0 0 0.023" mass="0.014" diaginertia="1e-05 1e-05 1e-05"/>
          <joint name="MFJ2" axis="1 0 0" range="0 1.571"/>
          <geom name="C_mfproximal" size="0.01 0.0225" pos="0 0 0.0225"/>
          <body name="mfmiddle" pos="0 0 0.045">
            <inertial pos="0 0 0.012" mass="0.012" diaginertia="1e-05 1e-05 1e-05"/>
            <joint name="MFJ1" axis="1 0 0" range="0 1.571"/>
            <geom name="C_mfmiddle" size="0.00805 0.0125" pos="0 0 0.0125"/>
            <body name="mfdistal" pos="0 0 0.025">
              <inertial pos="0 0 0.015" mass="0.01" diaginertia="1e-05 1e-05 1e-05"/>
              <joint name="MFJ0" axis="1 0 0" range="0 1.571"/>
              <geom name="C_mfdistal" class="distal" size="0.00705 0.012" pos="0 0 0.012"/>
              <site name="tip_middle" pos="0 -0.00705 0.018"/>
            </body>
          </body>
        </body>
      </body>
      <body name="rfknuckle" pos="-0.011 0 0.095">
        <inertial pos="0 0 0" mass="0.008" diaginertia="1e-05 1e-05 1e-05"/>
        <joint name="RFJ3" axis="0 1 0" range="-0.349 0.349"/>
        <body name="rfproximal">
          <inertial pos="0 0 0.023" mass="0.014" diaginertia="1e-05 1e-05 1e-05"/>
          <joint name="RFJ2" axis="1 0 0" range="0 1.571"/>
          <geom name="C_rfproximal" size="0.01 0.0225" pos="0 0 0.0225"/>
          <body name="rfmiddle" pos="0 0 0.045">
            <inertial pos="0 0 0.012" mass="0.012" diaginertia="1e-05 1e-05 1e-05"/>
            <joint name="RFJ1" axis="1 0 0" range="0 1.571"/>
            <geom name="C_rfmiddle" size="0.00805 0.0125" pos="0 0 0.0125"/>
            <body name="rfdistal" pos="0 0 0.025">
              <inertial pos="0 0 0.015" mass="0.01" diaginertia="1e-05 1e-05 1e-05"/>
              <joint name="RFJ0" axis="1 0 0" range="0 1.571"/>
              <geom name="C_rfdistal" class="distal" size="0.00705 0.012" pos="0 0 0.012"/>
              <site name="tip_ring" pos="0 -0.00705 0.018"/>
            </body>
          </body>
        </body>
      </body>
      <body name="lfmetacarpal" pos="-0.017 0 0.044">
        <inertial pos="-0.014 0.001 0.014" mass="0.075" diaginertia="1e-05 1e-05 1e-05"/>
        <joint name="LFJ4" axis="0.570977 0 0.820966" range="0 0.785"/>
        <geom name="C_lfmetacarpal" type="box" size="0.0095 0.0111 0.025" pos="-0.0165 0 0.01"/>
        <body name="lfknuckle" pos="-0.017 0 0.044">
          <inertial pos="0 0 0" mass="0.008" diaginertia="1e-05 1e-05 1e-05"/>
          <joint name="LFJ3" axis="0 1 0" range="-0.349 0.349"/>
          <body name="lfproximal">
            <inertial pos="0 0 0.023" mass="0.014" diaginertia="1e-05 1e-05 1e-05"/>
            <joint name="LFJ2" axis="1 0 0" range="0 1.571"/>
            <geom name="C_lfproximal" size="0.01 0.0225" pos="0 0 0.0225"/>
            <body name="lfmiddle" pos="0 0 0.045">
              <inertial pos="0 0 0.012" mass="0.012" diaginertia="1e-05 1e-05 1e-05"/>
              <joint name="LFJ1" axis="1 0 0" range="0 1.571"/>
              <geom name="C_lfmiddle" size="0.00805 0.0125" pos="0 0 0.0125"/>
              <body name="lfdistal" pos="0 0 0.025">
                <inertial pos="0 0 0.015" mass="0.01" diaginertia="1e-05 1e-05 1e-05"/>
                <joint name="LFJ0" axis="1 0 0" range="0 1.571"/>
                <geom name="C_lfdistal" class="distal" size="0.00705 0.012" pos="0 0 0.012"/>
                <site name="tip_little" pos="0 -0.00705 0.018"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="thbase" pos="0.034 -0.009 0.029" quat="0.923956 0 0.382499 0">
        <inertial pos="0 0 0" mass="0.01" diaginertia="1e-05 1e-05 1e-05"/>
        <joint name="THJ4" axis="0 0 -1" range="-1.047 1.047"/>
        <body name="thproximal">
          <inertial pos="0 0 0.017" mass="0.016" diaginertia="1e-05 1e-05 1e-05"/>
          <joint name="THJ3" axis="1 0 0" range="0 1.222"/>
          <geom name="C_thproximal" size="0.013 0.019" pos="0 0 0.019"/>
          <body name="thhub" pos="0 0 0.038">
            <inertial pos="0 0 0" mass="0.002" diaginertia="1e-05 1e-05 1e-05"/>
            <joint name="THJ2" axis="1 0 0" range="-0.209 0.209"/>
            <body name="thmiddle">
              <inertial pos="0 0 0.016" mass="0.016" diaginertia="1e-05 1e-05 1e-05"/>
              <joint name="THJ1" axis="0 1 0" range="-0.524 0.524"/>
              <geom name="C_thmiddle" size="0.011 0.016" pos="0 0 0.016"/>
              <body name="thdistal" pos="0 0 0.032">
                <inertial pos="0 0 0.016" mass="0.016" diaginertia="1e-05 1e-05 1e-05"/>
                <joint name="THJ0" axis="0 1 0" range="-1.571 0"/>
                <geom name="C_thdistal" class="distal" size="0.00918 0.013" pos="0 0 0.013"/>
                <site name="tip_thumb" pos="-0.00918 0 0.02"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position class="position" name="FFJ3" joint="FFJ3" ctrlrange="-0.349 0.349"/>
    <position class="position" name="FFJ2" joint="FFJ2" ctrlrange="0 1.571"/>
    <position class="position" name="FFJ1" joint="FFJ1" ctrlrange="0 1.571"/>
    <position class="position" name="FFJ0" joint="FFJ0" ctrlrange="0 1.571"/>
    <position class="position" name="MFJ3" joint="MFJ3" ctrlrange="-0.349 0.349"/>
    <position class="position" name="MFJ2" joint="MFJ2" ctrlrange="0 1.571"/>
    <position class="position" name="MFJ1" joint="MFJ1" ctrlrange="0 1.571"/>
    <position class="position" name="MFJ0" joint="MFJ0" ctrlrange="0 1.571"/>
    <position class="position" name="RFJ3" joint="RFJ3" ctrlrange="-0.349 0.349"/>
    <position class="position" name="RFJ2" joint="RFJ2" ctrlrange="0 1.571"/>
    <position class="position" name="RFJ1" joint="RFJ1" ctrlrange="0 1.571"/>
    <position class="position" name="RFJ0" joint="RFJ0" ctrlrange="0 1.571"/>
    <position class="position" name="LFJ4" joint="LFJ4" ctrlrange="0 0.785"/>
    <position class="position" name="LFJ3" joint="LFJ3" ctrlrange="-0.349 0.349"/>
    <position class="position" name="LFJ2" joint="LFJ2" ctrlrange="0 1.571"/>
    <position class="position" name="LFJ1" joint="LFJ1" ctrlrange="0 1.571"/>
    <position class="position" name="LFJ0" joint="LFJ0" ctrlrange="0 1.571"/>
    <position class="position" name="THJ4" joint="THJ4" ctrlrange="-1.047 1.047"/>
    <position class="position" name="THJ3" joint="THJ3" ctrlrange="0 1.222"/>
    <position class="position" name="THJ2" joint="THJ2" ctrlrange="-0.209 0.209"/>
    <position class="position" name="THJ1" joint="THJ1" ctrlrange="-0.524 0.524"/>
    <position class="position" name="THJ0" joint="THJ0" ctrlrange="-1.571 0"/>
  </actuator>
</mujoco>
