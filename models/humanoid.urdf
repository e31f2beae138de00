<?xml version="1.0"?>
<!--
  humanoid.urdf: a Toro-sized torque-controlled humanoid for the dcm_drake DCM walking studies.
  Our own model, not DLR's: no CAD, only boxes/cylinders/spheres.

  Targets (DLR Toro, Englsberger et al., Humanoids 2014): 76.4 kg, 1.74 m. This model: 75.6 kg,
  head top 1.71 m in the nominal stance (1.81 m with straight legs), CoM 0.922 m above the soles.

  Frames and units: SI units. Every link frame is x forward, y left, z up in the zero
  configuration (straight legs, arms hanging, torso upright); in the nominal stance the pelvis
  and feet are level. The floating base is `pelvis` (root link, no joint to world).

  Joint sign convention:
    * Pitch joints: positive angle = anatomical flexion, on both sides.
        hip_pitch (+ = thigh swings forward), knee (+ = shank swings backward),
        ankle_pitch (+ = dorsiflexion, toes up), shoulder_pitch (+ = arm swings forward),
        elbow (+ = forearm swings forward/up).
      Hence hip_pitch, ankle_pitch, shoulder_pitch and elbow rotate about -y, the knee about +y.
      Pelvis upright with a flat foot  <=>  hip_pitch + ankle_pitch = knee.
    * Roll (about +x) and yaw (about +z) axes are NOT mirrored: the right-hand rule about the same
      axis on both sides. Positive hip_roll / ankle_roll / shoulder_roll tilt the child towards +y
      (abduction on the left, adduction on the right); the right side's limits are the left's mirrored.
  Nominal stance (see dcm_drake/robot.py): knee 0.98, hip_pitch 0.503, ankle_pitch 0.477 rad (the
  0.013 rad split off the symmetric 0.49/0.49 puts the CoM over the sole centres), elbow 0.30 rad.
  Hip-pitch axis to ankle axes 2 * 0.43 * cos(0.49) = 0.759 m = 88 % of the 0.86 m maximum, so
  the legs keep room to stretch in long steps and on stairs (the knee Jacobian stays well
  conditioned). Static knee torque in that stance, half the weight on each sole centre: 60 N m
  (limit 200 N m).

  Mass distribution. de Leva (1996) male segment fractions applied to 76.4 kg, and what we use:
      trunk        43.46 % = 33.2 kg -> pelvis 10.0 + torso 21.0 = 31.0 kg
      head+neck     6.94 % =  5.3 kg -> 3.0 kg (cameras only; the rest sits in the torso electronics)
      upper arm     2.71 % =  2.1 kg -> 2.0 kg + 0.8 kg shoulder drive
      forearm+hand  2.23 % =  1.7 kg -> 1.6 kg
      thigh        14.16 % = 10.8 kg -> 7.4 kg + hip drives 1.4 (yaw) + 2.2 (roll) = 11.0 kg
      shank         4.33 % =  3.3 kg -> 3.6 kg (ankle drives mounted high on the shank)
      foot          1.37 % =  1.0 kg -> 1.3 kg foot + 0.5 kg ankle cross (F/T sensor, sole plate)
  CoM offsets: thigh CoM 0.183 m below the hip (42.5 % of the length; de Leva: 41 %), shank CoM
  0.172 m below the knee (40 %; de Leva 45 %, moved up for the drives), torso CoM 0.17 m above the waist joint (power
  electronics and computers low in the torso). Inertias: each link's mass spread over its main
  primitive (solid box / cylinder / sphere formulas about the CoM), diagonal in the link frame;
  thigh and shank: solid cylinders of the full segment length (0.43 m), r = 0.06 / 0.045 m.

  Segment lengths: thigh 0.43 m, shank 0.43 m (hip pitch axis - knee - ankle axes), ankle axes
  0.09 m above the sole, hip centres 0.10 m lateral (feet 0.20 m apart), biacromial 0.44 m,
  upper arm 0.28 m, forearm 0.26 m. Thigh and shank from anthropometry for H = 1.74 m: Winter,
  Biomechanics and Motor Control of Human Movement (4th ed. 2009, Fig. 4.1): thigh 0.245 H =
  0.426 m, leg 0.246 H = 0.428 m; de Leva, J. Biomech. 29(9):1223-1230 (1996), male, stature
  1.741 m: thigh 0.422 m (hip joint centre - knee joint centre), shank 0.434 m (knee joint centre
  - lateral malleolus). Rounded to 0.43 m each. (The earlier 0.40 m legs had to stand at 98 % of
  full extension to reach the 0.94 m CoM height.)

  Actuation (Toro-like magnitudes): effort hip/knee 150-200 N m, ankle pitch 150, ankle roll 100,
  torso 150, shoulders 80, elbow 40 N m. Ankle pitch range -0.9 (plantarflexion) to +0.9 rad
  (dorsiflexion; was +0.6 with the shorter, straighter legs: the nominal stance alone now uses
  0.48 rad and a trailing leg adds ~0.2 rad). Velocity limits 3.5 rad/s (hip/knee), 4 (ankle),
  2 (torso), 3 (arms); Drake's simulation does not enforce velocity limits, they are for planners and checks.
  Viscous joint damping 1.0 N m s/rad (legs, torso) and 0.5 (arms): harmonic-drive friction order.
  Reflected rotor inertia: Toro's joints are ILM frameless motors with Harmonic Drive gears (LWR
  technology). Rotor plus wave generator ~3e-5 kg m^2 (legs, torso) and ~1e-5 (arms), gear ratio
  100, i.e. 0.3 and 0.1 kg m^2 reflected. Representative of that drive class, not a datasheet.

  Contact: ONLY four r = 0.01 m spheres per foot, centred 0.01 m above the sole corners, so their
  lowest points span the 0.22 x 0.11 m sole polygon exactly (a box foot with point contact gives a
  single contact point and rocks). No other collision geometry, so no self-collision filtering is
  needed. Proximity properties are matched by dcm_drake.robot.add_ground(): mu = 1.0,
  point-contact stiffness 2e6 N/m per geometry (1e6 N/m combined with the ground; ~0.1 mm sinkage
  under 1/8 of the weight per sphere), relaxation_time 0.01 s (the dissipation that the SAP
  approximation uses: overdamped, hence steady contact), and Hunt-Crossley dissipation 20 s/m
  (used only by the TAMSI / lagged / similar approximations).

  Frames l_sole / r_sole: at the sole centre on the sole plane, axes parallel to the foot frame
  (z up). The foot frame's origin is at the ankle-axes intersection, 0.02 m behind the sole centre.
  Generated from primitive formulas; edit values consistently (masses <-> inertias).
-->
<robot name="humanoid" xmlns:drake="http://drake.mit.edu">
  <material name="dark"><color rgba="0.20 0.22 0.25 1"/></material>
  <material name="grey"><color rgba="0.62 0.64 0.68 1"/></material>
  <material name="blue"><color rgba="0.16 0.38 0.70 1"/></material>
  <material name="light"><color rgba="0.85 0.86 0.88 1"/></material>
  <material name="orange"><color rgba="0.93 0.50 0.12 1"/></material>
  <material name="black"><color rgba="0.08 0.08 0.08 1"/></material>

  <!-- Floating base. Origin 0.12 m above the hip centres; houses the hip-yaw drives. -->
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.0913333" ixy="0" ixz="0" iyy="0.0433333" iyz="0" izz="0.102"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry><box size="0.18 0.3 0.14"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <!-- Upper body: frame, computers, power electronics. -->
  <link name="torso">
    <inertial>
      <origin xyz="-0.01 0 0.17" rpy="0 0 0"/>
      <mass value="21"/>
      <inertia ixx="0.4823" ixy="0" ixz="0" iyy="0.3647" iyz="0" izz="0.287"/>
    </inertial>
    <visual>
      <origin xyz="-0.01 0 0.22" rpy="0 0 0"/>
      <geometry><box size="0.22 0.34 0.4"/></geometry>
      <material name="light"/>
    </visual>
    <visual>
      <origin xyz="0.11 0 0.26" rpy="0 0 0"/>
      <geometry><box size="0.06 0.24 0.16"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.08"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="torso_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="torso"/>
    <origin xyz="0 0 0.09" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="150" velocity="2"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <!-- Head (cameras); rigidly mounted, no neck DoF. -->
  <link name="head">
    <inertial>
      <origin xyz="0.01 0 0.13" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.012" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.012"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.07"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <geometry><sphere radius="0.1"/></geometry>
      <material name="light"/>
    </visual>
    <visual>
      <origin xyz="0.085 0 0.14" rpy="0 0 0"/>
      <geometry><box size="0.04 0.14 0.05"/></geometry>
      <material name="black"/>
    </visual>
  </link>
  <joint name="neck" type="fixed">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0 0 0.42" rpy="0 0 0"/>
  </joint>

  <link name="l_shoulder_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.000926667" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.000926667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="l_shoulder_link"/>
    <origin xyz="0 0.22 0.36" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5" upper="3" effort="80" velocity="3"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="l_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0140792" ixy="0" ixz="0" iyy="0.0140792" iyz="0" izz="0.002025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.28"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="l_shoulder_roll" type="revolute">
    <parent link="l_shoulder_link"/>
    <child link="l_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="2.6" effort="80" velocity="3"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <!-- Forearm including the hand. -->
  <link name="l_forearm">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00965333" ixy="0" ixz="0" iyy="0.00965333" iyz="0" izz="0.00128"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.26"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.28" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper_arm"/>
    <child link="l_forearm"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.3" effort="40" velocity="3"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="l_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.001295" ixy="0" ixz="0" iyy="0.001295" iyz="0" izz="0.00175"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.06"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="l_hip_yaw_link"/>
    <origin xyz="0 0.1 -0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="0.7" effort="150" velocity="3.5"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="l_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.2"/>
      <inertia ixx="0.0033275" ixy="0" ixz="0" iyy="0.00525708" iyz="0" izz="0.00525708"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.055" length="0.14"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l_hip_roll" type="revolute">
    <parent link="l_hip_yaw_link"/>
    <child link="l_hip_roll_link"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.45" upper="0.8" effort="200" velocity="3.5"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <!-- Thigh incl. hip-pitch and knee drives; CoM 42.5 % of the length below the hip (de Leva 41 %). -->
  <link name="l_thigh">
    <inertial>
      <origin xyz="0 0 -0.183" rpy="0 0 0"/>
      <mass value="7.4"/>
      <inertia ixx="0.120682" ixy="0" ixz="0" iyy="0.120682" iyz="0" izz="0.01332"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.215" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.37"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l_hip_pitch" type="revolute">
    <parent link="l_hip_roll_link"/>
    <child link="l_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.5" upper="1.9" effort="200" velocity="3.5"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <!-- Shank incl. ankle drives (mounted high to keep the distal mass low). -->
  <link name="l_shank">
    <inertial>
      <origin xyz="0 0 -0.172" rpy="0 0 0"/>
      <mass value="3.6"/>
      <inertia ixx="0.0572925" ixy="0" ixz="0" iyy="0.0572925" iyz="0" izz="0.003645"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.215" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.38"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.055" length="0.12"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l_knee" type="revolute">
    <parent link="l_thigh"/>
    <child link="l_shank"/>
    <origin xyz="0 0 -0.43" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.3" effort="200" velocity="3.5"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="l_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00030625" ixy="0" ixz="0" iyy="0.000490625" iyz="0" izz="0.000490625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.035" length="0.09"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="l_ankle_pitch" type="revolute">
    <parent link="l_shank"/>
    <child link="l_ankle_link"/>
    <origin xyz="0 0 -0.43" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.9" upper="0.9" effort="150" velocity="4"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <!-- Foot: sole 0.22 x 0.11 m, sole plane 0.09 m below the ankle axes. Contact = only the four r = 0.01 m corner spheres; their lowest points are the sole corners. -->
  <link name="l_foot">
    <inertial>
      <origin xyz="0.02 0 -0.06" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.00170083" ixy="0" ixz="0" iyy="0.00563333" iyz="0" izz="0.00655417"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 -0.065" rpy="0 0 0"/>
      <geometry><box size="0.22 0.11 0.05"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.02 0 -0.088" rpy="0 0 0"/>
      <geometry><box size="0.22 0.11 0.004"/></geometry>
      <material name="orange"/>
    </visual>
    <collision name="l_sole_toe_left">
      <origin xyz="0.13 0.055 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="1.0"/>
        <drake:mu_static value="1.0"/>
        <drake:point_contact_stiffness value="2.0e6"/>
        <drake:hunt_crossley_dissipation value="20.0"/>
        <drake:relaxation_time value="0.01"/>
      </drake:proximity_properties>
    </collision>
    <collision name="l_sole_toe_right">
      <origin xyz="0.13 -0.055 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="1.0"/>
        <drake:mu_static value="1.0"/>
        <drake:point_contact_stiffness value="2.0e6"/>
        <drake:hunt_crossley_dissipation value="20.0"/>
        <drake:relaxation_time value="0.01"/>
      </drake:proximity_properties>
    </collision>
    <collision name="l_sole_heel_left">
      <origin xyz="-0.09 0.055 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="1.0"/>
        <drake:mu_static value="1.0"/>
        <drake:point_contact_stiffness value="2.0e6"/>
        <drake:hunt_crossley_dissipation value="20.0"/>
        <drake:relaxation_time value="0.01"/>
      </drake:proximity_properties>
    </collision>
    <collision name="l_sole_heel_right">
      <origin xyz="-0.09 -0.055 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="1.0"/>
        <drake:mu_static value="1.0"/>
        <drake:point_contact_stiffness value="2.0e6"/>
        <drake:hunt_crossley_dissipation value="20.0"/>
        <drake:relaxation_time value="0.01"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="l_ankle_roll" type="revolute">
    <parent link="l_ankle_link"/>
    <child link="l_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="100" velocity="4"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <frame name="l_sole" link="l_foot" xyz="0.02 0 -0.09" rpy="0 0 0"/>

  <link name="r_shoulder_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.000926667" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.000926667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder_link"/>
    <origin xyz="0 -0.22 0.36" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5" upper="3" effort="80" velocity="3"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="r_upper_arm">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0140792" ixy="0" ixz="0" iyy="0.0140792" iyz="0" izz="0.002025"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.14" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.28"/></geometry>
      <material name="grey"/>
    </visual>
  </link>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.6" upper="0.2" effort="80" velocity="3"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <!-- Forearm including the hand. -->
  <link name="r_forearm">
    <inertial>
      <origin xyz="0 0 -0.12" rpy="0 0 0"/>
      <mass value="1.6"/>
      <inertia ixx="0.00965333" ixy="0" ixz="0" iyy="0.00965333" iyz="0" izz="0.00128"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.26"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.28" rpy="0 0 0"/>
      <geometry><sphere radius="0.045"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.28" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.3" effort="40" velocity="3"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="r_hip_yaw_link">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.001295" ixy="0" ixz="0" iyy="0.001295" iyz="0" izz="0.00175"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.06"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="r_hip_yaw" type="revolute">
    <parent link="pelvis"/>
    <child link="r_hip_yaw_link"/>
    <origin xyz="0 -0.1 -0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7" upper="0.7" effort="150" velocity="3.5"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="r_hip_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.2"/>
      <inertia ixx="0.0033275" ixy="0" ixz="0" iyy="0.00525708" iyz="0" izz="0.00525708"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.055" length="0.14"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="r_hip_roll" type="revolute">
    <parent link="r_hip_yaw_link"/>
    <child link="r_hip_roll_link"/>
    <origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="0.45" effort="200" velocity="3.5"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <!-- Thigh incl. hip-pitch and knee drives; CoM 42.5 % of the length below the hip (de Leva 41 %). -->
  <link name="r_thigh">
    <inertial>
      <origin xyz="0 0 -0.183" rpy="0 0 0"/>
      <mass value="7.4"/>
      <inertia ixx="0.120682" ixy="0" ixz="0" iyy="0.120682" iyz="0" izz="0.01332"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.215" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.37"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="r_hip_pitch" type="revolute">
    <parent link="r_hip_roll_link"/>
    <child link="r_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.5" upper="1.9" effort="200" velocity="3.5"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <!-- Shank incl. ankle drives (mounted high to keep the distal mass low). -->
  <link name="r_shank">
    <inertial>
      <origin xyz="0 0 -0.172" rpy="0 0 0"/>
      <mass value="3.6"/>
      <inertia ixx="0.0572925" ixy="0" ixz="0" iyy="0.0572925" iyz="0" izz="0.003645"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.215" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.38"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.055" length="0.12"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="r_knee" type="revolute">
    <parent link="r_thigh"/>
    <child link="r_shank"/>
    <origin xyz="0 0 -0.43" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="2.3" effort="200" velocity="3.5"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <link name="r_ankle_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00030625" ixy="0" ixz="0" iyy="0.000490625" iyz="0" izz="0.000490625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 1.5708 0"/>
      <geometry><cylinder radius="0.035" length="0.09"/></geometry>
      <material name="dark"/>
    </visual>
  </link>
  <joint name="r_ankle_pitch" type="revolute">
    <parent link="r_shank"/>
    <child link="r_ankle_link"/>
    <origin xyz="0 0 -0.43" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.9" upper="0.9" effort="150" velocity="4"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <!-- Foot: sole 0.22 x 0.11 m, sole plane 0.09 m below the ankle axes. Contact = only the four r = 0.01 m corner spheres; their lowest points are the sole corners. -->
  <link name="r_foot">
    <inertial>
      <origin xyz="0.02 0 -0.06" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.00170083" ixy="0" ixz="0" iyy="0.00563333" iyz="0" izz="0.00655417"/>
    </inertial>
    <visual>
      <origin xyz="0.02 0 -0.065" rpy="0 0 0"/>
      <geometry><box size="0.22 0.11 0.05"/></geometry>
      <material name="grey"/>
    </visual>
    <visual>
      <origin xyz="0 0 -0.035" rpy="0 0 0"/>
      <geometry><box size="0.07 0.07 0.04"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.02 0 -0.088" rpy="0 0 0"/>
      <geometry><box size="0.22 0.11 0.004"/></geometry>
      <material name="orange"/>
    </visual>
    <collision name="r_sole_toe_left">
      <origin xyz="0.13 0.055 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="1.0"/>
        <drake:mu_static value="1.0"/>
        <drake:point_contact_stiffness value="2.0e6"/>
        <drake:hunt_crossley_dissipation value="20.0"/>
        <drake:relaxation_time value="0.01"/>
      </drake:proximity_properties>
    </collision>
    <collision name="r_sole_toe_right">
      <origin xyz="0.13 -0.055 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="1.0"/>
        <drake:mu_static value="1.0"/>
        <drake:point_contact_stiffness value="2.0e6"/>
        <drake:hunt_crossley_dissipation value="20.0"/>
        <drake:relaxation_time value="0.01"/>
      </drake:proximity_properties>
    </collision>
    <collision name="r_sole_heel_left">
      <origin xyz="-0.09 0.055 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="1.0"/>
        <drake:mu_static value="1.0"/>
        <drake:point_contact_stiffness value="2.0e6"/>
        <drake:hunt_crossley_dissipation value="20.0"/>
        <drake:relaxation_time value="0.01"/>
      </drake:proximity_properties>
    </collision>
    <collision name="r_sole_heel_right">
      <origin xyz="-0.09 -0.055 -0.08" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
      <drake:proximity_properties>
        <drake:mu_dynamic value="1.0"/>
        <drake:mu_static value="1.0"/>
        <drake:point_contact_stiffness value="2.0e6"/>
        <drake:hunt_crossley_dissipation value="20.0"/>
        <drake:relaxation_time value="0.01"/>
      </drake:proximity_properties>
    </collision>
  </link>
  <joint name="r_ankle_roll" type="revolute">
    <parent link="r_ankle_link"/>
    <child link="r_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.4" upper="0.4" effort="100" velocity="4"/>
    <dynamics damping="1" friction="0"/>
  </joint>
  <frame name="r_sole" link="r_foot" xyz="0.02 0 -0.09" rpy="0 0 0"/>

  <!-- One SimpleTransmission per revolute joint; actuator name = joint name. Drake reads
       drake:rotor_inertia and drake:gear_ratio and adds rotor_inertia * gear_ratio^2 (the
       reflected inertia) to the joint's diagonal of the mass matrix. Effort limits come from
       the joints' <limit effort>. -->
  <transmission type="SimpleTransmission" name="l_hip_yaw_transmission">
    <actuator name="l_hip_yaw">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="l_hip_yaw"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="l_hip_roll_transmission">
    <actuator name="l_hip_roll">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="l_hip_roll"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="l_hip_pitch_transmission">
    <actuator name="l_hip_pitch">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="l_hip_pitch"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="l_knee_transmission">
    <actuator name="l_knee">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="l_knee"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="l_ankle_pitch_transmission">
    <actuator name="l_ankle_pitch">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="l_ankle_pitch"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="l_ankle_roll_transmission">
    <actuator name="l_ankle_roll">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="l_ankle_roll"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="r_hip_yaw_transmission">
    <actuator name="r_hip_yaw">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="r_hip_yaw"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="r_hip_roll_transmission">
    <actuator name="r_hip_roll">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="r_hip_roll"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="r_hip_pitch_transmission">
    <actuator name="r_hip_pitch">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="r_hip_pitch"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="r_knee_transmission">
    <actuator name="r_knee">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="r_knee"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="r_ankle_pitch_transmission">
    <actuator name="r_ankle_pitch">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="r_ankle_pitch"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="r_ankle_roll_transmission">
    <actuator name="r_ankle_roll">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="r_ankle_roll"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="torso_yaw_transmission">
    <actuator name="torso_yaw">
      <drake:rotor_inertia value="3e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="torso_yaw"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="l_shoulder_pitch_transmission">
    <actuator name="l_shoulder_pitch">
      <drake:rotor_inertia value="1e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="l_shoulder_pitch"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="l_shoulder_roll_transmission">
    <actuator name="l_shoulder_roll">
      <drake:rotor_inertia value="1e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="l_shoulder_roll"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="l_elbow_transmission">
    <actuator name="l_elbow">
      <drake:rotor_inertia value="1e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="l_elbow"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="r_shoulder_pitch_transmission">
    <actuator name="r_shoulder_pitch">
      <drake:rotor_inertia value="1e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="r_shoulder_pitch"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="r_shoulder_roll_transmission">
    <actuator name="r_shoulder_roll">
      <drake:rotor_inertia value="1e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="r_shoulder_roll"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
  <transmission type="SimpleTransmission" name="r_elbow_transmission">
    <actuator name="r_elbow">
      <drake:rotor_inertia value="1e-05"/>
      <drake:gear_ratio value="100"/>
    </actuator>
    <joint name="r_elbow"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <mechanicalReduction>1</mechanicalReduction>
  </transmission>
</robot>
