%YAML:1.0
---
# An ideal stereo rig in pmf's calibration format (stereo_calibration.h), written by
# hand: the synthetic camera of tests/follow/person_depth_test.cc. 512x384
# like the paper's Bumblebee2 output, f = 400 px, baseline 0.12 m (paper 000
# section 2), no distortion, parallel cameras. X_right = R X_left + T, so the
# right camera 0.12 m to the right gives T = (-0.12, 0, 0) [m].
image_width: 512
image_height: 384
camera_matrix_left: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 400., 0., 256., 0., 400., 192., 0., 0., 1. ]
distortion_left: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
camera_matrix_right: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 400., 0., 256., 0., 400., 192., 0., 0., 1. ]
distortion_right: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
rotation: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]
translation: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -0.12, 0., 0. ]
