<library path="lib/libbodyguards_nodelets">
  <class name="bodyguards/GridPlannerNodelet" type="bodyguards::GridPlannerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>
      Grid planner: frontiers, potential risk zones and the safe map of the latest map,
      A* path planning with OMPL shortcutting and frontier queries (bodyguards core).
    </description>
  </class>
</library>
