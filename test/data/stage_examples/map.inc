# map.inc: floorplan and zone types, in the manner of Stage's own map.inc

define floorplan model
(
  # walls: dark, in every sensor, immovable
  color "gray30"
  boundary 1

  gui_nose 0
  gui_grid 0
  gui_move 0
  gui_outline 0
  gripper_return 0
  fiducial_return 0
  ranger_return 1
  obstacle_return 1
)

# a marked patch of floor: seen by nothing, in no one's way
define zone model
(
  color "orange"
  size [ 2.000 2.000 0.010 ]

  gui_nose 0
  gui_grid 0
  gui_move 1
  gui_outline 0

  obstacle_return 0
  ranger_return -1
)
