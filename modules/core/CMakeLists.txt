pmf_add_module(NAME core
  SRCS src/person.cc src/image.cc src/paths.cc src/uuid.cc
  DEPS absl::status absl::statusor opencv_core opencv_imgproc opencv_imgcodecs)
