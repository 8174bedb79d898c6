pmf_add_module(NAME core
  SRCS src/person.cc src/image.cc src/paths.cc src/uuid.cc src/config_checks.cc src/host_port.cc
  DEPS absl::status absl::statusor absl::strings opencv_core opencv_imgproc opencv_imgcodecs)
