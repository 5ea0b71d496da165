<?xml version="1.0"?>
<!-- ABB IRB 140, written for pathsafe from the published geometry (the manufacturer DH file
     abb_irb140_manufacturer.json and its sources): shoulder axis 0.352 m above the base, 0.070 m
     forward; upper arm 0.360 m; forearm 0.380 m from elbow to wrist centre; flange 0.065 m beyond
     the wrist centre. Speed limits and working ranges: the ABB IRB 140 data sheet (200, 200, 260,
     360, 360, 450 deg/s; +/-180, -90/+110, -230/+50, +/-200, +/-115, +/-400 deg), in rad and rad/s.
     Each joint origin lies on its axis where the DH origin of the manufacturer file lies, so the
     chain points (joint origins, then tool0) are that file's o_0 ... o_6 and q = 0 is the ABB
     calibration pose (upper arm vertical, forearm horizontal). "base" is a fixed frame beside the
     chain (the tree branches at base_link); link_6 - flange - tool0 are fixed joints folded into
     the chain; tool0 has the DH flange frame's orientation (z out of the flange). -->
<robot name="abb_irb140">
  <link name="base_link"/>
  <link name="base"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="flange"/>
  <link name="tool0"/>
  <joint name="base_link-base" type="fixed">
    <parent link="base_link"/><child link="base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/><child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="3.490658503988659"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/><child link="link_2"/>
    <origin xyz="0.070 0 0.352" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.9198621771937625" effort="0" velocity="3.490658503988659"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/><child link="link_3"/>
    <origin xyz="0 0 0.360" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-4.014257279586958" upper="0.8726646259971648" effort="0" velocity="4.537856055185257"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/><child link="link_4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-3.490658503988659" upper="3.490658503988659" effort="0" velocity="6.283185307179586"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/><child link="link_5"/>
    <origin xyz="0.380 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.007128639793479" upper="2.007128639793479" effort="0" velocity="6.283185307179586"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/><child link="link_6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-6.981317007977318" upper="6.981317007977318" effort="0" velocity="7.853981633974483"/>
  </joint>
  <joint name="link_6-flange" type="fixed">
    <parent link="link_6"/><child link="flange"/>
    <origin xyz="0.065 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <parent link="flange"/><child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
