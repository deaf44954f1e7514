<?xml version="1.0"?>
<!-- One agent of a mission on the field test bed, on the agent's own ROS master (roslaunch
     starts it): its simulated platform (sim_node hosting this agent only: motion and sensing
     from the world file, as its base and sensors would be), its robot_node or operator_node,
     and its field_link to the others over the radio. `bodyguards testbed` starts one per agent,
     each in its own network namespace (docs/field_link.md); by hand:
       BODYGUARDS_LINK_KEY=... roslaunch bodyguards testbed_agent.launch agent:=robot_0 robots:=2 \
           peers:=/tmp/peers.yaml x:=2.5 y:=47.5 control_dir:=/tmp/bg_control start_wall:=1766300000 -->
<launch>
  <arg name="agent" doc="operator or robot_INDEX: the agent this host is"/>
  <arg name="mission" default="tiny_rooms" doc="a mission name in worlds/ or a path to a mission YAML"/>
  <arg name="robots" default="2" doc="team size"/>
  <arg name="seed" default="0" doc="as bodyguards run --seed (every host of a mission the same)"/>
  <arg name="method" default="bodyguards"/>
  <arg name="rate" default="1.0" doc="simulated seconds per wall-clock second"/>
  <arg name="out" default="$(optenv PWD /tmp)/results/$(arg agent)" doc="this host's summary.json and link counts"/>
  <arg name="peers" doc="every agent's field_link address (YAML {agent: tcp://HOST:PORT})"/>
  <arg name="x" default="0.0" doc="the agent's start in the world frame [m] (its map frame's origin)"/>
  <arg name="y" default="0.0" doc="the agent's start in the world frame [m]"/>
  <arg name="control_dir" default="" doc="the referee's control channel (bodyguards.field.control); empty: none"/>
  <arg name="start_wall" default="0.0" doc="wall-clock time of mission time 0 [s since the epoch], the same on every host"/>
  <arg name="resume" default="[]" doc="[t, x, y]: a robot's platform started again at mission time t where its base had stopped"/>
  <arg name="operator" value="$(eval agent == 'operator')"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="bodyguards" type="sim_node" name="sim_node" output="log" required="true">
    <rosparam command="load" file="$(find bodyguards)/config/sim.yaml"/>
    <param name="mission" value="$(arg mission)"/>
    <param name="worlds_dir" value="$(find bodyguards)/worlds"/>
    <param name="robots" value="$(arg robots)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="method" value="$(arg method)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="out" value="$(arg out)"/>
    <param name="lockstep" value="false"/>
    <rosparam param="agents" subst_value="true">[$(arg agent)]</rosparam>
    <param name="control_dir" value="$(arg control_dir)" type="str"/>
    <param name="start_wall" value="$(arg start_wall)" type="double"/>
    <rosparam param="resume" subst_value="true">$(arg resume)</rosparam>
  </node>

  <group ns="$(arg agent)">
    <node if="$(arg operator)" pkg="bodyguards" type="operator_node" name="operator_node" output="log">
      <rosparam command="load" file="$(find bodyguards)/config/operator.yaml"/>
      <param name="method" value="$(arg method)"/>
    </node>
    <node unless="$(arg operator)" pkg="bodyguards" type="robot_node" name="robot_node" output="log">
      <rosparam command="load" file="$(find bodyguards)/config/robot.yaml"/>
      <param name="method" value="$(arg method)"/>
    </node>
    <node pkg="bodyguards" type="field_link" name="field_link" output="log">
      <param name="name" value="$(arg agent)"/>
      <rosparam command="load" file="$(arg peers)" param="peers"/>
      <rosparam param="world_pose" subst_value="true">[$(arg x), $(arg y), 0.0]</rosparam>
      <param name="counts_out" value="$(arg out)/link_counts.json"/>
    </node>
  </group>
</launch>
