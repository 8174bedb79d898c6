# pmf: the command-line client (analyze, health, calibrate, faces, video, target, identify).
# The drawing is a small library of its own so tests can call it without gRPC.
add_library(pmf_client_annotate STATIC annotate.cc)
add_library(pmf::client_annotate ALIAS pmf_client_annotate)
target_include_directories(pmf_client_annotate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(pmf_client_annotate PUBLIC cxx_std_20)
target_link_libraries(pmf_client_annotate
  PUBLIC pmf::core opencv_core
  PRIVATE opencv_imgproc pmf_warnings)

# `pmf calibrate`'s side without gRPC (main.cc makes the Analyze call).
add_library(pmf_client_calibrate STATIC calibrate_command.cc)
add_library(pmf::client_calibrate ALIAS pmf_client_calibrate)
target_include_directories(pmf_client_calibrate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(pmf_client_calibrate PUBLIC cxx_std_20)
target_link_libraries(pmf_client_calibrate
  PUBLIC pmf::core pmf::geometry
  PRIVATE pmf_warnings)

# Analyze's proto people as the drawing's plain values: `pmf` and the tests
# that draw what the real server found.
add_library(pmf_client_wire STATIC wire_people.cc)
add_library(pmf::client_wire ALIAS pmf_client_wire)
target_include_directories(pmf_client_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(pmf_client_wire PUBLIC cxx_std_20)
target_link_libraries(pmf_client_wire
  PUBLIC pmf::client_annotate pmf::proto pmf::core
  PRIVATE pmf_warnings)

# The channel, token, TLS and error wording every client of pmf-server shares:
# `pmf` and pmf-console (console/).
add_library(pmf_client_rpc STATIC client_rpc.cc)
add_library(pmf::client_rpc ALIAS pmf_client_rpc)
target_include_directories(pmf_client_rpc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(pmf_client_rpc PUBLIC cxx_std_20)
target_link_libraries(pmf_client_rpc
  PUBLIC PkgConfig::GRPC
  PRIVATE absl::status absl::strings pmf_warnings)

add_executable(pmf main.cc faces_command.cc target_command.cc video_command.cc)
target_link_libraries(pmf PRIVATE
  pmf::client_rpc pmf::client_annotate pmf::client_calibrate pmf::client_wire pmf::proto pmf::core opencv_core
  opencv_imgcodecs opencv_videoio pmf_warnings)
