<?xml version="1.0"?>
<!-- One robot's mapping and navigation in its namespace, in place of gmapping and move_base:
     mapper_node (map from base_scan and tf), navigator_node named move_base (the move_base
     action, move_base_simple/goal, cmd_vel) and a grid planner nodelet planning on the
     navigator's footprint-inflated map (move_base/inflated_map, service move_base/plan_path).
     Included by stage.launch and scout_mini.launch. -->
<launch>
  <arg name="name" doc="the robot's namespace, robot_INDEX"/>
  <arg name="mapper" default="true" doc="run mapper_node (false: another SLAM publishes NAME/map)"/>
  <arg name="navigator" default="true" doc="run navigator_node and its planner (false: a real move_base)"/>
  <arg name="resolution" default="0.2" doc="map cell size [m] (the mission resolution)"/>
  <arg name="scan" default="base_scan" doc="the laser topic, relative to the namespace"/>
  <arg name="map" default="map" doc="the map the navigator plans on, relative to the namespace"/>
  <arg name="base_config" default="$(find bodyguards)/config/scout_mini.yaml" doc="footprint and limits"/>
  <arg name="lattice_frame" default="" doc="simulation: put the map's cells on this frame's (the ground truth's, world)"/>
  <arg name="inflation_radius" default="-1" doc="navigator: obstacle inflation [m]; &lt; 0: base_config's, else the footprint's inscribed radius"/>
  <group ns="$(arg name)">
    <node if="$(arg mapper)" pkg="bodyguards" type="mapper_node" name="mapper" output="log">
      <param name="resolution" value="$(arg resolution)"/>
      <param name="lattice_frame" value="$(arg lattice_frame)"/>
      <remap from="base_scan" to="$(arg scan)"/>
    </node>
    <group if="$(arg navigator)">
      <node pkg="bodyguards" type="navigator_node" name="move_base" output="log">
        <rosparam command="load" file="$(arg base_config)"/>
        <param if="$(eval float(arg('inflation_radius')) >= 0)" name="inflation_radius" value="$(arg inflation_radius)"/>
        <remap from="map" to="$(arg map)"/>
      </node>
      <group ns="move_base">
        <node pkg="nodelet" type="nodelet" name="global_planner" output="log"
              args="standalone bodyguards/GridPlannerNodelet">
          <remap from="map" to="inflated_map"/>
          <param name="hole_area" value="0.0"/>
          <param name="publish_markers" value="false"/>
        </node>
      </group>
    </group>
  </group>
</launch>
