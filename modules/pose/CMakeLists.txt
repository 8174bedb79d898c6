pmf_add_module(NAME pose
  SRCS src/decoder.cc src/flat_model.cc src/letterbox.cc src/movenet.cc src/opencv_network.cc src/pool_or_caller.cc
       src/small_people.cc src/xnnpack_graph.cc src/xnnpack_network.cc
  DEPS pmf::core opencv_dnn opencv_imgproc
  PRIVATE_DEPS absl::strings XNNPACK::XNNPACK ZLIB::ZLIB)
