<?xml version="1.0"?>
<!-- One real Scout-mini's platform, in its namespace: what robot_node (launch/robot.launch)
     needs underneath, i.e. what stage.launch simulates. By default the stack the paper ran:
       - the AgileX base driver (scout_ros: scout_base/scout_base_node, CAN "can0") publishing
         NAME/odom and tf NAME/odom -> NAME/base_link, driven by NAME/cmd_vel;
       - your laser driver (not started here) publishing NAME/scan in a frame tf knows, with
         its static base_link -> laser transform (laser_frame, laser_x/y/yaw);
       - gmapping (slam_gmapping) publishing NAME/map and tf NAME/map -> NAME/odom at the
         mission resolution;
       - move_base (navfn + DWA, costmaps on NAME/map and the laser), footprint and limits
         from config/scout_mini.yaml.
     gmapping, move_base and scout_ros are not packaged for Debian: slam:=bodyguards and
     nav:=bodyguards run mapper_node and navigator_node (with the grid planner) in their place,
     with the same topics, frames and action.
       roslaunch bodyguards scout_mini.launch name:=robot_0
       roslaunch bodyguards robot.launch name:=robot_0 x:=0 y:=0 yaw:=0      (the planner) -->
<launch>
  <arg name="name" default="robot_0" doc="namespace and frame prefix: robot_INDEX"/>
  <arg name="slam" default="gmapping" doc="gmapping or bodyguards (mapper_node)"/>
  <arg name="nav" default="move_base" doc="move_base or bodyguards (navigator_node + grid planner)"/>
  <arg name="base" default="true" doc="start the Scout-mini base driver (scout_ros)"/>
  <arg name="port" default="can0" doc="the base's CAN interface (or serial port)"/>
  <arg name="scan" default="scan" doc="the laser topic, relative to the namespace"/>
  <arg name="laser_frame" default="$(arg name)/laser" doc="the laser's frame"/>
  <arg name="laser_x" default="0.0" doc="laser position on the base [m]"/>
  <arg name="laser_y" default="0.0" doc="[m]"/>
  <arg name="laser_yaw" default="0.0" doc="[rad]"/>
  <arg name="static_laser_tf" default="true" doc="publish base_link -> laser (false: a robot description does)"/>
  <arg name="resolution" default="0.2" doc="map cell size [m] (the paper: 0.2)"/>
  <arg name="sensor_range" default="8.0" doc="laser range used for mapping [m] (the paper: 8)"/>
  <arg name="config" default="$(find bodyguards)/config/scout_mini.yaml" doc="footprint and limits"/>

  <group ns="$(arg name)">
    <node if="$(arg base)" pkg="scout_base" type="scout_base_node" name="scout_base_node" output="screen">
      <param name="port_name" value="$(arg port)"/>
      <param name="is_scout_mini" value="true"/>
      <param name="is_scout_omni" value="false"/>
      <param name="simulated_robot" value="false"/>
      <param name="odom_frame" value="$(arg name)/odom"/>
      <param name="base_frame" value="$(arg name)/base_link"/>
      <param name="odom_topic_name" value="odom"/>
      <param name="pub_tf" value="true"/>
      <remap from="/cmd_vel" to="cmd_vel"/>  <!-- the driver listens on /cmd_vel -->
    </node>
    <node if="$(arg static_laser_tf)" pkg="tf2_ros" type="static_transform_publisher" name="laser_tf"
          args="$(arg laser_x) $(arg laser_y) 0 $(arg laser_yaw) 0 0 $(arg name)/base_link $(arg laser_frame)"/>

    <node if="$(eval slam == 'gmapping')" pkg="gmapping" type="slam_gmapping" name="slam_gmapping" output="log">
      <param name="base_frame" value="$(arg name)/base_link"/>
      <param name="odom_frame" value="$(arg name)/odom"/>
      <param name="map_frame" value="$(arg name)/map"/>
      <param name="delta" value="$(arg resolution)"/>
      <param name="maxUrange" value="$(arg sensor_range)"/>
      <param name="map_update_interval" value="1.0"/>
      <param name="xmin" value="-10.0"/> <param name="ymin" value="-10.0"/>
      <param name="xmax" value="10.0"/> <param name="ymax" value="10.0"/>
      <remap from="scan" to="$(arg scan)"/>
    </node>

    <node if="$(eval nav == 'move_base')" pkg="move_base" type="move_base" name="move_base" output="log">
      <rosparam command="load" file="$(arg config)"/>
      <param name="base_global_planner" value="navfn/NavfnROS"/>
      <param name="base_local_planner" value="dwa_local_planner/DWAPlannerROS"/>
      <param name="controller_frequency" value="10.0"/>
      <param name="planner_patience" value="5.0"/>
      <param name="NavfnROS/allow_unknown" value="true"/>
      <rosparam subst_value="true">
        global_costmap:
          global_frame: $(arg name)/map
          robot_base_frame: $(arg name)/base_link
          update_frequency: 1.0
          plugins:
            - {name: static, type: "costmap_2d::StaticLayer"}
            - {name: inflation, type: "costmap_2d::InflationLayer"}
          static: {map_topic: map, track_unknown_space: true, subscribe_to_updates: true}
          inflation: {inflation_radius: 0.6}
        local_costmap:
          global_frame: $(arg name)/odom
          robot_base_frame: $(arg name)/base_link
          rolling_window: true
          width: 4.0
          height: 4.0
          resolution: 0.05
          update_frequency: 5.0
          plugins:
            - {name: obstacles, type: "costmap_2d::ObstacleLayer"}
            - {name: inflation, type: "costmap_2d::InflationLayer"}
          obstacles:
            observation_sources: laser
            laser: {sensor_frame: $(arg laser_frame), data_type: LaserScan, topic: $(arg scan), marking: true, clearing: true}
          inflation: {inflation_radius: 0.6}
      </rosparam>
    </node>
  </group>

  <include file="$(find bodyguards)/launch/platform_nav.launch">
    <arg name="name" value="$(arg name)"/>
    <arg name="mapper" value="$(eval slam == 'bodyguards')"/>
    <arg name="navigator" value="$(eval nav == 'bodyguards')"/>
    <arg name="resolution" value="$(arg resolution)"/>
    <arg name="scan" value="$(arg scan)"/>
    <arg name="base_config" value="$(arg config)"/>
  </include>
</launch>
