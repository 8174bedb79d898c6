# Stereo depth on OpenCV's aloe pair (ground-truth disparity) and the
# chessboard pairs; depth from the bytes a robot sends; a person's distance from depth.
pmf_add_test(NAME follow_depth_test
  SRCS stereo_depth_test.cc stereo_calibration_test.cc person_depth_test.cc frame_depth_test.cc
  DEPS pmf::follow opencv_imgcodecs)
target_compile_definitions(follow_depth_test PRIVATE
  PMF_FOLLOW_LABELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/labels")

# The target filter, the controller's limits and states, and the closed loop:
# a simulated person walks, turns and is occluded; a simulated robot follows.
pmf_add_test(NAME follow_control_test
  SRCS target_filter_test.cc follow_controller_test.cc closed_loop_test.cc
  DEPS pmf::follow)
