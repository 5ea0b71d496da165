<?xml version="1.0"?>
<!-- A chain with a floating joint on it: pathsafe rejects it, naming the joint. -->
<robot name="floating">
  <link name="base"/><link name="l1"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="floating"><parent link="l1"/><child link="tip"/><origin xyz="0.3 0 0"/></joint>
</robot>
