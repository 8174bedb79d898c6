# Following one person (paper 000, reference.md 3.8-3.9): per frame the
# people the pose stage finds, their distance from depth, which of them is
# the target (modules/target_id) and the controller's command (modules/follow).
# Composes those modules, and keeps the target models on disk (target_store)
# or in a fleet's database (postgres_target_store);
# knows nothing of gRPC. turn_memory_budget bounds the memory of the turns
# being built, server-wide.
pmf_add_module(NAME following
  SRCS src/following_config.cc src/follow_session.cc src/target_store.cc src/clothing.cc
       src/turn_memory_budget.cc src/postgres_target_store.cc
  DEPS pmf::core pmf::color pmf::pipeline pmf::target_id pmf::follow pmf::postgres
  PRIVATE_DEPS absl::strings)
