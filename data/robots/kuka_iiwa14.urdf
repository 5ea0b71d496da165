<?xml version="1.0"?>
<!-- KUKA LBR iiwa 14 R820, written for pathsafe from public data: the link offsets of
     IFL-CAMP/iiwa_stack iiwa_description/urdf/iiwa14.xacro (0.1575, 0.2025, 0.2045, 0.2155,
     0.1845, 0.2155, 0.081 m between joint origins, 0.045 m from joint 7 to the flange; sums
     0.36, 0.42, 0.40, 0.126 m as in KUKA's media-flange DH data used by kuka_iiwa14.json), the
     data-sheet speed limits (85, 85, 100, 75, 130, 135, 135 deg/s) and hard limits (+/-170,
     +/-120, +/-170, +/-120, +/-170, +/-120, +/-175 deg), in rad and rad/s. Joint frames are
     aligned with the base at q = 0 (arm straight up); axes as in kuka_iiwa14.json's DH chain,
     so the flange frame and the task Jacobian equal that file's at every q. The joint origins
     are where the physical joints are, not the DH origins, so the link segments differ. -->
<robot name="kuka_iiwa14">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="link_7"/>
  <link name="flange"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="0" velocity="1.4835298641951802"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0 0 0.2025" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="0" velocity="1.4835298641951802"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0 0.2045" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="0" velocity="1.7453292519943295"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="0" velocity="1.3089969389957472"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0 0 0.1845" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="0" velocity="2.2689280275926285"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="0" velocity="2.356194490192345"/>
  </joint>
  <joint name="joint_7" type="revolute">
    <parent link="link_6"/><child link="link_7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="0" velocity="2.356194490192345"/>
  </joint>
  <joint name="link_7-flange" type="fixed">
    <parent link="link_7"/><child link="flange"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
</robot>
