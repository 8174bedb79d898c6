# Social cues of one person (reference.md 3.7): attention (where the head
# points, from the face mesh, or the head keypoints for faces seen small),
# the engagement zone and waving over a track's frames. The stream module
# keeps them per track.
pmf_add_module(NAME social
  SRCS src/attention.cc src/head_pose.cc src/head_orientation.cc src/engagement.cc
  DEPS pmf::core pmf::geometry pmf::face opencv_calib3d
  PRIVATE_DEPS absl::strings)
