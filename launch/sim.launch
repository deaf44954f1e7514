<?xml version="1.0"?>
<!-- A whole mission in simulation: the embedded simulator behind ROS interfaces (sim_node),
     the comm relay on the ground truth, the operator node and one robot node per robot.
     Ends (and writes OUT/summary.json) when the operator reaches the goal.
     platform:=kinematic: sim_node also moves the robots, maps for them and serves their
     move_base. platform:=stage: stage_sim (lasers, odometry, diff drive, /clock) and, per robot,
     mapper_node, the grid planner and navigator_node do (platform_nav.launch); sim_node follows
     the robots' true poses. robot_node, comm_relay and operator_node are the same on both.
       roslaunch bodyguards sim.launch mission:=tiny_rooms robots:=2
       roslaunch bodyguards sim.launch mission:=tiny_rooms robots:=2 platform:=stage rate:=4 -->
<launch>
  <arg name="mission" default="tiny_rooms" doc="a mission name in worlds/ or a path to a mission YAML"/>
  <arg name="robots" default="2" doc="team size, 1 to 4"/>
  <arg name="method" default="bodyguards" doc="bodyguards, bodyguards-ring or reference"/>
  <arg name="seed" default="0" doc="jitters adversaries and (kinematic) robot starts, as bodyguards run --seed; stage: also the laser noise"/>
  <arg name="out" default="$(optenv PWD /tmp)/results" doc="directory for summary.json, relay_log.jsonl, mission.bag"/>
  <arg name="rate" default="1.0" doc="simulated seconds per wall-clock second"/>
  <arg name="rviz" default="false" doc="start RViz with the mission's layout (rviz_launcher: one group per robot, the view fitted to the world; needs rviz installed)"/>
  <arg name="bag" default="false" doc="record OUT/mission.bag with rosbag record"/>
  <arg name="exit" default="true" doc="shut the launch down when the mission ends"/>
  <arg name="grid_planner" default="false" doc="also run the grid planner nodelet on each robot's merged map"/>
  <arg name="platform" default="kinematic" doc="kinematic (sim_node moves the robots) or stage (stage_sim, mapper, navigator)"/>
  <arg name="range_noise" default="0.0" doc="platform stage: laser range noise, standard deviation [m]"/>
  <arg name="resolution" default="0.2" doc="platform stage: the mappers' cell size [m] (the mission resolution)"/>
  <arg name="inflation_radius" default="0.45" doc="platform stage: navigators' obstacle inflation [m]; 0.45 &gt; the Scout-mini's circumscribed radius (0.42), so a robot can always turn where it stands"/>
  <arg name="fail" default="" doc="robots that fail, e.g. '1@100 2@300' (ROBOT@TIME [s]): they stop and fall silent; empty: the mission's faults"/>
  <arg name="packet_loss" default="-1" doc="probability that one delivery attempt is lost, retried while in range; negative: the mission's"/>
  <arg name="pose_noise" default="-1" doc="bound of each robot's pose error on its map [m] (stage: its odometry drifts); negative: the mission's"/>
  <arg name="tablet" default="false" doc="operator_node serves the operator's tablet page (docs/tablet.md)"/>
  <arg name="tablet_address" default="127.0.0.1:8090" doc="with tablet: [HOST:]PORT of the page; another host than localhost needs BODYGUARDS_TABLET_KEY in the environment"/>
  <arg name="stage" value="$(eval arg('platform') == 'stage')"/>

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
    <param name="platform" value="$(arg platform)"/>
    <param name="fail" value="$(arg fail)" type="str"/>
    <param name="pose_noise" value="$(arg pose_noise)" type="double"/>
  </node>

  <group if="$(arg stage)">
    <!-- The same mission and team as sim_node: both place the robots by stage_setup.load_setup. -->
    <node pkg="bodyguards" type="stage_sim" name="stage_sim" output="screen" required="$(arg exit)">
      <param name="mission" value="$(arg mission)"/>
      <param name="worlds_dir" value="$(find bodyguards)/worlds"/>
      <param name="robots" value="$(arg robots)"/>
      <param name="rate" value="$(arg rate)"/>
      <param name="range_noise" value="$(arg range_noise)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="pose_noise" value="$(arg pose_noise)" type="double"/>
    </node>
    <include file="$(find bodyguards)/launch/platform_nav.launch" if="$(eval int(arg('robots')) >= 1)">
      <arg name="name" value="robot_0"/> <arg name="resolution" value="$(arg resolution)"/>
      <arg name="lattice_frame" value="world"/> <arg name="inflation_radius" value="$(arg inflation_radius)"/>
    </include>
    <include file="$(find bodyguards)/launch/platform_nav.launch" if="$(eval int(arg('robots')) >= 2)">
      <arg name="name" value="robot_1"/> <arg name="resolution" value="$(arg resolution)"/>
      <arg name="lattice_frame" value="world"/> <arg name="inflation_radius" value="$(arg inflation_radius)"/>
    </include>
    <include file="$(find bodyguards)/launch/platform_nav.launch" if="$(eval int(arg('robots')) >= 3)">
      <arg name="name" value="robot_2"/> <arg name="resolution" value="$(arg resolution)"/>
      <arg name="lattice_frame" value="world"/> <arg name="inflation_radius" value="$(arg inflation_radius)"/>
    </include>
    <include file="$(find bodyguards)/launch/platform_nav.launch" if="$(eval int(arg('robots')) >= 4)">
      <arg name="name" value="robot_3"/> <arg name="resolution" value="$(arg resolution)"/>
      <arg name="lattice_frame" value="world"/> <arg name="inflation_radius" value="$(arg inflation_radius)"/>
    </include>
  </group>

  <node pkg="bodyguards" type="comm_relay" name="comm_relay" output="log">
    <rosparam command="load" file="$(find bodyguards)/config/comm_relay.yaml"/>
    <param name="mode" value="sim"/>
    <param name="mission" value="$(arg mission)"/>
    <param name="worlds_dir" value="$(find bodyguards)/worlds"/>
    <param name="log_path" value="$(arg out)/relay_log.jsonl"/>
    <param name="packet_loss" value="$(arg packet_loss)" type="double"/>
    <param name="seed" value="$(arg seed)"/>
  </node>

  <group ns="operator">
    <node pkg="bodyguards" type="operator_node" name="operator_node" output="log">
      <rosparam command="load" file="$(find bodyguards)/config/operator.yaml"/>
      <param name="method" value="$(arg method)"/>
      <param name="tablet" value="$(arg tablet_address)" type="str" if="$(arg tablet)"/>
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
  <node if="$(arg rviz)" pkg="bodyguards" type="rviz_launcher" name="rviz"
        args="--mission $(arg mission) --worlds $(find bodyguards)/worlds --robots $(arg robots)"/>
</launch>
