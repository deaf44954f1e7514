# willow_style.inc: robot, sensor and map types for willow_style.world

define hokuyo ranger
(
  sensor
  (
    range [ 0.02 5.6 ]
    fov 240.0
    samples 683
  )
  # generic model properties
  color "black"
  size [ 0.05 0.05 0.07 ]
)

# an old-style (Stage 3) laser
define sicklaser laser
(
  range_max 8.0
  fov 180.0
  samples 361
  size [ 0.156 0.155 0.19 ]
)

define erratic position
(
  #size [0.44 0.40 0.25]
  size [ 0.40 0.38 0.22 ]
  origin [ -0.04 0.000 0.000 0.000 ]
  gui_nose 1
  drive "diff"
  hokuyo( pose [ 0.100 0.000 0.000 0.000 ] )
)

define floorplan model
(
  # dark, quiet walls
  color "gray25"

  # a bounding box around the bitmap
  boundary 1

  gui_nose 0
  gui_grid 0
  gui_outline 0
  gui_move 0
  gripper_return 0
  fiducial_return 0
  laser_return 1
  ranger_return 1
)
