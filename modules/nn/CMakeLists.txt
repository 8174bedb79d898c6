# Convolutional networks on XNNPACK (pose's MoveNet, faces' ResNet): pmf's
# flat model of layers and weights, its XNNPACK subgraph, and the choice of
# thread pool or caller per inference.
pmf_add_module(NAME nn
  SRCS src/depthwise_convolution.cc src/flat_model.cc src/operator_sequence.cc src/pointwise_convolution.cc src/pool_or_caller.cc
       src/subgraph_builder.cc src/split_wide_blocks.cc
       src/value_ranges.cc src/xnnpack_graph.cc
  DEPS pmf::core
  PRIVATE_DEPS absl::strings XNNPACK::XNNPACK ZLIB::ZLIB)
