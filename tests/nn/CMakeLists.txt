pmf_add_test(NAME nn_unit_test
  SRCS flat_model_test.cc int8_graph_test.cc pool_or_caller_test.cc xnnpack_graph_test.cc
  DEPS pmf::nn ZLIB::ZLIB)
