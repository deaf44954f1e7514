# pioneer.inc: a Pioneer 2-DX-like robot with sonars, a gripper and a fiducial finder

define p2dx_sonar_sensor sensor ( range [ 0 5.0 ] fov 15 samples 1 size [ 0.01 0.05 0.01 ] )

define p2dx_sonar ranger
(
  # four of the ring's sonars
  p2dx_sonar_sensor( pose [ 0.075 0.130 0 90 ] )
  p2dx_sonar_sensor( pose [ 0.115 0.115 0 50 ] )
  p2dx_sonar_sensor( pose [ 0.115 -0.115 0 -50 ] )
  p2dx_sonar_sensor( pose [ 0.075 -0.130 0 -90 ] )
)

define pioneer_base position
(
  color "red"
  drive "diff"
  gui_nose 1
  obstacle_return 1
  ranger_return 0.5
  blob_return 1
  fiducial_return 1

  localization "gps"
  localization_origin [ 0 0 0 0 ]
  odom_error [ 0.03 0.03 0.00 0.05 ]
  velocity_bounds [ -0.5 0.5 0 0 0 0 -90.0 90.0 ]
  acceleration_bounds [ -0.5 0.5 0 0 0 0 -90 90.0 ]

  mass 23.0
  watts 2.0
)

define pioneer2dx pioneer_base
(
  size [ 0.440 0.380 0.220 ]
  origin [ -0.040 0.000 0.000 0.000 ]

  # the body, seen from above: an octagon-ish shell
  block(
    points 8
    point[0] [ -0.20 0.12 ]
    point[1] [ -0.20 -0.12 ]
    point[2] [ -0.12 -0.19 ]
    point[3] [ 0.12 -0.19 ]
    point[4] [ 0.22 -0.10 ]
    point[5] [ 0.22 0.10 ]
    point[6] [ 0.12 0.19 ]
    point[7] [ -0.12 0.19 ]
    z [ 0 0.22 ]
  )

  p2dx_sonar( )
  gripper( pose [ 0.230 0 -0.20 0 ] color "gray" paddle_size [ 0.66 0.1 0.4 ] autosnatch 0 )
  fiducial( range_max 5 range_max_id 5 fov 180 )
  blobfinder( colors_count 2 colors [ "red" "blue" ] image [ 80 60 ] range 5 fov 60 )
)
