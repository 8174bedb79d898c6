# modules/following without the pose model: the server-wide memory budget of
# the turns being built.
pmf_add_test(NAME following_unit_test
  SRCS turn_memory_budget_test.cc
  DEPS pmf::following)
