# The stereo wheelchair's back end (paper 000 section 2, reference.md 3.9):
# stereo calibration from chessboards (stereo_calibration), depth from a
# rectified pair or a depth map (frame_depth) and a person's distance from it
# (stereo_depth, person_depth); the target's filtered floor position
# (target_filter) and the follow controller with its states (follow_controller).
pmf_add_module(NAME follow
  SRCS src/stereo_calibration.cc src/stereo_images.cc src/stereo_depth.cc src/frame_depth.cc
       src/person_depth.cc
       src/target_filter.cc src/follow_controller.cc
  DEPS pmf::core opencv_calib3d opencv_imgproc Eigen3::Eigen)
