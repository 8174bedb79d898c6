# The people tracker (reference.md 3.7): scores, Kalman filter, association
# (greedy, Hungarian), forgetting. No gRPC, no models.
pmf_add_module(NAME tracking
  SRCS src/tracker.cc src/scores.cc src/kalman.cc src/hungarian.cc
  DEPS pmf::core pmf::color Eigen3::Eigen
  PRIVATE_DEPS absl::strings)
