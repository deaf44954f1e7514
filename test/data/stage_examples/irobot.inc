# irobot.inc: Roomba- and Create-like robots with bumpers

define roomba position
(
  size [ 0.33 0.33 0.10 ]
  drive "diff"
  color "gray50"
  obstacle_return 1

  # a 12-gon standing for the round shell
  block(
    points 12
    point[0] [ 1.000 0.000 ]
    point[1] [ 0.866 0.500 ]
    point[2] [ 0.500 0.866 ]
    point[3] [ 0.000 1.000 ]
    point[4] [ -0.500 0.866 ]
    point[5] [ -0.866 0.500 ]
    point[6] [ -1.000 0.000 ]
    point[7] [ -0.866 -0.500 ]
    point[8] [ -0.500 -0.866 ]
    point[9] [ 0.000 -1.000 ]
    point[10] [ 0.500 -0.866 ]
    point[11] [ 0.866 -0.500 ]
    z [ 0 1 ]
  )

  bumper(
    bcount 2
    bpose[0] [ 0.12 0.08 0 45 ]
    bpose[1] [ 0.12 -0.08 0 -45 ]
    blength 0.1
  )
)

define create roomba ( color "gray90" )
