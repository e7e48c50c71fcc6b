<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE bodies_system SYSTEM "../../../templates/bodies.dtd">
<bodies_system>
    <links display_range="-2.2 2.2 -2.2 2.2 -2.2 2.2" view_angle="-37 32">
      <link_rigid num="1" name="Upper Arm">
        <joint type="S_EULER_XYZ" q_initial="0 0 0" q_min="-3.1416 -3.1416 -3.1416" q_max="3.1416 3.1416 3.1416"/>
        <physical>
          <mass>1</mass>
          <com_location>0.0 0.0 0.2</com_location>
          <end_location>0.0 0.0 0.4</end_location>
          <inertia ref="com">
            <Ixx>0.013358333333333</Ixx>
            <Iyy>0.013358333333333</Iyy>
            <Izz>0.00005</Izz>
            <Ixy>0.0</Ixy>
            <Ixz>0.0</Ixz>
            <Iyz>0.0</Iyz>
          </inertia>
        </physical>
        <parent>
          <num>0</num>
          <location>0.0 0.0 0.0</location>
        </parent>
      </link_rigid>
      <link_rigid num="2" name="Lower Arm">
        <joint type="S_EULER_XYZ" q_initial="0 0 0" q_min="-3.1416 -3.1416 -3.1416" q_max="3.1416 3.1416 3.1416"/>
        <physical>
          <mass>1</mass>
          <com_location>0.0 0.0 0.2</com_location>
          <end_location>0.0 0.0 0.4</end_location>
          <inertia ref="com">
            <Ixx>0.013358333333333</Ixx>
            <Iyy>0.013358333333333</Iyy>
            <Izz>0.00005</Izz>
            <Ixy>0.0</Ixy>
            <Ixz>0.0</Ixz>
            <Iyz>0.0</Iyz>
          </inertia>
        </physical>
        <parent>
          <num>1</num>
          <location>0.0 0.0 0.4</location>
        </parent>
      </link_rigid>
    </links>
</bodies_system>