# 8 clients of the real pmf-server binary: mixed, hostile and abandoned calls
# on both services (following_calls.cc: Identify, Follow, CreateTargetModel).
pmf_add_test(NAME load_test
  SRCS load_test.cc following_calls.cc
  DEPS pmf::server_lib pmf_identify_testing opencv_imgcodecs opencv_imgproc
  LABELS load)
target_compile_definitions(load_test PRIVATE PMF_SERVER_BINARY="$<TARGET_FILE:pmf-server>")
add_dependencies(load_test pmf-server)
