# 8 clients of the real pmf-server binary: mixed, hostile and abandoned calls.
pmf_add_test(NAME load_test
  SRCS load_test.cc
  DEPS pmf::server_lib opencv_imgcodecs opencv_imgproc
  LABELS load)
target_compile_definitions(load_test PRIVATE PMF_SERVER_BINARY="$<TARGET_FILE:pmf-server>")
add_dependencies(load_test pmf-server)
