pmf_add_module(NAME pose
  SRCS src/decoder.cc src/letterbox.cc src/movenet.cc src/opencv_network.cc
       src/small_people.cc src/far_people.cc src/xnnpack_network.cc
  DEPS pmf::core pmf::nn opencv_dnn opencv_imgproc
  PRIVATE_DEPS absl::strings)
