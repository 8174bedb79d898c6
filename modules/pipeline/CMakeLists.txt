pmf_add_module(NAME pipeline
  SRCS src/pipeline.cc
  DEPS pmf::core pmf::pose pmf::geometry pmf::color
  PRIVATE_DEPS absl::strings)
