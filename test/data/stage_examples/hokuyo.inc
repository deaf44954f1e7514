# hokuyo.inc: a Hokuyo URG-like scanner

define hokuyolaser ranger
(
  sensor(
    range [ 0.02 4.0 ]
    fov 240.0
    samples 240
    noise [ 0.0 0.01 0.0 ]
  )
  color "black"
  size [ 0.050 0.050 0.100 ]
  block( points 4
         point[0] [ 0 0 ]
         point[1] [ 0 1 ]
         point[2] [ 1 1 ]
         point[3] [ 1 0 ]
         z [ 0 1 ] )
)
