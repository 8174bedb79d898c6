# The tracker on hand-built observations: eq. 4 at its corners, each score,
# the Kalman filter, greedy vs Hungarian association.
pmf_add_test(NAME tracking_unit_test
  SRCS forget_test.cc scores_test.cc kalman_test.cc hungarian_test.cc tracker_test.cc
  DEPS pmf::tracking)

# Scripted scenarios with ground-truth identities (appear, walk, sit, cross,
# turn away, leave and return) replayed through the tracker; prints ID
# switches, fragmentations, false tracks and MOTA per configuration.
pmf_add_test(NAME tracking_scenario_test
  SRCS scenario.cc scenario_test.cc
  DEPS pmf::tracking)
