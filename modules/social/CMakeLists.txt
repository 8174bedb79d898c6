# Social cues of one person from the keypoints and the floor position
# (reference.md 3.7): attention (facing the robot) and the engagement zone
# and waving over a track's frames. The stream module keeps them per track.
pmf_add_module(NAME social
  SRCS src/attention.cc src/engagement.cc
  DEPS pmf::core pmf::geometry
  PRIVATE_DEPS absl::strings)
