pmf_add_module(NAME pipeline
  SRCS src/face_stage.cc src/far_people_reuse.cc src/pipeline.cc src/second_look.cc src/stream_memory.cc
  DEPS pmf::core pmf::pose pmf::geometry pmf::social pmf::color pmf::face pmf::face_gallery
  PRIVATE_DEPS opencv_imgcodecs absl::strings)
