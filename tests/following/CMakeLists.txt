# modules/following without the pose model: the server-wide memory budget of
# the turns being built.
pmf_add_test(NAME following_unit_test
  SRCS turn_memory_budget_test.cc
  DEPS pmf::following)

# The Follow stream's per-frame steps (modules/following) with the real pose
# model: which stages finding the people runs, and their clothing colours.
pmf_add_test(NAME following_model_test
  SRCS follow_session_test.cc
  DEPS pmf::following opencv_imgcodecs
  LABELS model)
