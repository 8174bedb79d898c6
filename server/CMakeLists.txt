# pmf_server_lib: the gRPC services, config loading and conversions, shared by
# the pmf-server binary and the tests in tests/server.

add_library(pmf_server_lib STATIC
  access.cc
  analysis_admission.cc
  analysis_rpcs.cc
  analyze_request.cc
  data_dir.cc
  depth_convert.cc
  face_rpcs.cc
  following_service.cc
  keep_warm.cc
  listen_port.cc
  people_service.cc
  proto_convert.cc
  server.cc
  server_config.cc
  status_mapping.cc
  store_config.cc
  stream_route.cc
  stream_watchers.cc
  track_convert.cc
  track_rpcs.cc
  watch_config.cc
  watch_rpcs.cc)
add_library(pmf::server_lib ALIAS pmf_server_lib)
# Headers are included as "server/<file>.h" from the project root.
target_include_directories(pmf_server_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(pmf_server_lib PUBLIC cxx_std_20)
target_link_libraries(pmf_server_lib
  PUBLIC pmf::proto pmf::config pmf::stream pmf::pipeline pmf::tracking pmf::target_id pmf::follow pmf::following pmf::core PkgConfig::GRPC protobuf::libprotobuf
         spdlog::spdlog absl::strings ${GRPC_REFLECTION_LIB}
  PRIVATE pmf_warnings)

add_executable(pmf-server main.cc)
target_link_libraries(pmf-server PRIVATE pmf_server_lib Threads::Threads pmf_warnings)
