# sick.inc: a SICK LMS200-like scanner, built in four defines

define sicksensor sensor
(
  range [ 0.0 8.0 ]
  fov 180
  samples 361
  color_rgba [ 0 0 1 0.2 ]
)

define sickcommon ranger
(
  color "blue"
  size [ 0.156 0.155 0.190 ]
)

define sickbase sickcommon
(
  # a box with its cable bump at the back
  block(
    points 6
    point[0] [ 0.00 0.00 ]
    point[1] [ 0.00 1.00 ]
    point[2] [ 0.80 1.00 ]
    point[3] [ 0.80 0.75 ]
    point[4] [ 1.00 0.75 ]
    point[5] [ 1.00 0.25 ]
    z [ 0 1 ]
  )
)

define sicklaser sickbase ( sicksensor( ) )
