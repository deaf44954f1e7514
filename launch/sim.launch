<?xml version="1.0"?>
<!-- A whole mission in simulation: the embedded simulator behind ROS interfaces (sim_node),
     the comm relay on the ground truth, the operator node and one robot node per robot.
     Ends (and writes OUT/summary.json) when the operator reaches the goal.
       roslaunch bodyguards sim.launch mission:=tiny_rooms robots:=2 -->
<launch>
  <arg name="mission" default="tiny_rooms" doc="a mission name in worlds/ or a path to a mission YAML"/>
  <arg name="robots" default="2" doc="team size, 1 to 4"/>
  <arg name="method" default="bodyguards" doc="bodyguards, bodyguards-ring or reference"/>
  <arg name="seed" default="0" doc="jitters adversaries and robot starts, as bodyguards run --seed"/>
  <arg name="out" default="$(optenv PWD /tmp)/results" doc="directory for summary.json, relay_log.jsonl, mission.bag"/>
  <arg name="rate" default="1.0" doc="simulated seconds per wall-clock second"/>
  <arg name="rviz" default="false" doc="start RViz with config/bodyguards.rviz (needs rviz installed)"/>
  <arg name="bag" default="false" doc="record OUT/mission.bag with rosbag record"/>
  <arg name="exit" default="true" doc="shut the launch down when the mission ends"/>
  <arg name="grid_planner" default="false" doc="also run the grid planner nodelet on each robot's merged map"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="bodyguards" type="sim_node" name="sim_node" output="screen" required="$(arg exit)">
    <rosparam command="load" file="$(find bodyguards)/config/sim.yaml"/>
    <param name="mission" value="$(arg mission)"/>
    <param name="worlds_dir" value="$(find bodyguards)/worlds"/>
    <param name="robots" value="$(arg robots)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="method" value="$(arg method)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="out" value="$(arg out)"/>
    <param name="exit_on_done" value="$(arg exit)"/>
  </node>

  <node pkg="bodyguards" type="comm_relay" name="comm_relay" output="log">
    <rosparam command="load" file="$(find bodyguards)/config/comm_relay.yaml"/>
    <param name="mode" value="sim"/>
    <param name="mission" value="$(arg mission)"/>
    <param name="worlds_dir" value="$(find bodyguards)/worlds"/>
    <param name="log_path" value="$(arg out)/relay_log.jsonl"/>
  </node>

  <group ns="operator">
    <node pkg="bodyguards" type="operator_node" name="operator_node" output="log">
      <rosparam command="load" file="$(find bodyguards)/config/operator.yaml"/>
      <param name="method" value="$(arg method)"/>
    </node>
  </group>

  <include file="$(find bodyguards)/launch/sim_robot.launch" if="$(eval int(arg('robots')) >= 1)">
    <arg name="index" value="0"/> <arg name="method" value="$(arg method)"/>
    <arg name="grid_planner" value="$(arg grid_planner)"/>
  </include>
  <include file="$(find bodyguards)/launch/sim_robot.launch" if="$(eval int(arg('robots')) >= 2)">
    <arg name="index" value="1"/> <arg name="method" value="$(arg method)"/>
    <arg name="grid_planner" value="$(arg grid_planner)"/>
  </include>
  <include file="$(find bodyguards)/launch/sim_robot.launch" if="$(eval int(arg('robots')) >= 3)">
    <arg name="index" value="2"/> <arg name="method" value="$(arg method)"/>
    <arg name="grid_planner" value="$(arg grid_planner)"/>
  </include>
  <include file="$(find bodyguards)/launch/sim_robot.launch" if="$(eval int(arg('robots')) >= 4)">
    <arg name="index" value="3"/> <arg name="method" value="$(arg method)"/>
    <arg name="grid_planner" value="$(arg grid_planner)"/>
  </include>

  <node if="$(arg bag)" pkg="rosbag" type="record" name="record" output="log"
        args="-O $(arg out)/mission.bag -e '/clock|/tf|/tf_static|/mission/.*|/comm/.*|/operator/(map|safe_map|potential_risk_zones|temporary_goal|safe_path|pose|mode|markers)|/robot_[0-9]+/(map|merged_map|plan|plan_path|mode|markers|adversaries|odom)'"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find bodyguards)/config/bodyguards.rviz"/>
</launch>
