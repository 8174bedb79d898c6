# Server tests start the real server in-process on 127.0.0.1:0 and talk to it
# through a real channel. Unit: no model needed. Integration: the real pose
# model from scripts/setup.
pmf_add_test(NAME server_test
  SRCS status_mapping_test.cc proto_convert_test.cc server_config_test.cc people_service_test.cc
       inflight_limit_test.cc data_dir_test.cc listen_port_test.cc exif_orientation_test.cc
       stream_watchers_test.cc
  DEPS pmf::server_lib opencv_imgcodecs opencv_imgproc
  LABELS unit)
# ConfigKeysTest reads the key reference from the source tree.
target_compile_definitions(server_test
  PRIVATE PMF_CONFIGURATION_DOC="${PROJECT_SOURCE_DIR}/docs/configuration.md")

pmf_add_test(NAME server_integration_test
  SRCS people_service_integration_test.cc
  DEPS pmf::server_lib opencv_imgcodecs opencv_imgproc
  LABELS integration)

# pmf-server as a child process (flags, port file, signals).
pmf_add_test(NAME server_binary_test
  SRCS server_binary_test.cc
  DEPS pmf::server_lib
  LABELS unit)
target_compile_definitions(server_binary_test PRIVATE PMF_SERVER_BINARY="$<TARGET_FILE:pmf-server>")
add_dependencies(server_binary_test pmf-server)

# Faces end to end: real pose + dlib models, the gallery on disk, the real binary under SIGKILL.
pmf_add_test(NAME server_faces_test
  SRCS faces_integration_test.cc
  DEPS pmf::server_lib opencv_imgcodecs opencv_imgproc
  LABELS integration)
target_compile_definitions(server_faces_test PRIVATE PMF_SERVER_BINARY="$<TARGET_FILE:pmf-server>")
add_dependencies(server_faces_test pmf-server)

# The face RPCs with a fake face embedder: the real server and pose model, no dlib weights.
pmf_add_test(NAME server_fake_embedder_faces_test
  SRCS fake_embedder_faces_test.cc
  DEPS pmf::server_lib opencv_imgcodecs opencv_imgproc
  LABELS integration)

# `pmf faces ...` and `pmf analyze` (the real CLI) against the real pmf-server binary.
pmf_add_test(NAME server_faces_cli_test
  SRCS faces_cli_test.cc
  DEPS pmf::server_lib pmf::client_wire opencv_imgcodecs opencv_imgproc
  LABELS integration)
target_compile_definitions(server_faces_cli_test PRIVATE
  PMF_SERVER_BINARY="$<TARGET_FILE:pmf-server>" PMF_CLIENT_BINARY="$<TARGET_FILE:pmf>")
add_dependencies(server_faces_cli_test pmf-server pmf)

# The tracker through the real server: stable track ids, tracker RPCs, queries,
# StreamAnalyze over opencv's vtest.avi.
pmf_add_test(NAME server_tracking_test
  SRCS tracking_integration_test.cc
  DEPS pmf::server_lib opencv_imgcodecs opencv_videoio
  LABELS integration)

# Tracked people, social events, FindPeople's query and roles to and from
# protos (the sentences and the matching themselves: tests/stream).
pmf_add_test(NAME server_track_convert_test
  SRCS track_convert_test.cc
  DEPS pmf::server_lib
  LABELS unit)

# `pmf video` (the real CLI) on opencv's vtest.avi against the real pmf-server binary.
pmf_add_test(NAME server_video_cli_test
  SRCS video_cli_test.cc
  DEPS pmf::server_lib opencv_videoio
  LABELS integration)
target_compile_definitions(server_video_cli_test PRIVATE
  PMF_SERVER_BINARY="$<TARGET_FILE:pmf-server>" PMF_CLIENT_BINARY="$<TARGET_FILE:pmf>")
add_dependencies(server_video_cli_test pmf-server pmf)

# PersonFollowing end to end: target models from synthetic turns of real
# clothing, Identify, persistence across a restart, Follow, bad input.
pmf_add_test(NAME server_following_test
  SRCS following_integration_test.cc
  DEPS pmf::server_lib pmf_identify_testing opencv_imgcodecs
  LABELS integration)

# `pmf target ...` and `pmf identify` (the real CLI) against the real pmf-server binary.
pmf_add_test(NAME server_target_cli_test
  SRCS target_cli_test.cc
  DEPS pmf::server_lib pmf_identify_testing opencv_imgcodecs
  LABELS integration)
target_compile_definitions(server_target_cli_test PRIVATE
  PMF_SERVER_BINARY="$<TARGET_FILE:pmf-server>" PMF_CLIENT_BINARY="$<TARGET_FILE:pmf>")
add_dependencies(server_target_cli_test pmf-server pmf)

# Fast mode (carried face identities) against full recompute on replayed videos.
pmf_add_test(NAME server_speed_test
  SRCS speed_integration_test.cc
  DEPS pmf::server_lib opencv_imgcodecs opencv_imgproc opencv_videoio
  LABELS integration)

# ListStreams and WatchStreams: a watcher of a real vtest.avi stream (real
# pose model) gets the stream client's people and a JPEG; the refusals; a
# server stopping with watchers attached.
pmf_add_test(NAME server_watch_test
  SRCS watch_integration_test.cc
  DEPS pmf::server_lib opencv_imgcodecs opencv_videoio
  LABELS integration)

# Bearer token and TLS with real clients (the certificate is made by openssl).
pmf_add_test(NAME server_access_test
  SRCS access_test.cc
  DEPS pmf::server_lib
  LABELS integration)
target_compile_definitions(server_access_test PRIVATE PMF_CLIENT_BINARY="$<TARGET_FILE:pmf>")
add_dependencies(server_access_test pmf)

# SIGKILL in the middle of face writes, again and again: nothing acknowledged is lost.
pmf_add_test(NAME server_crash_safety_test
  SRCS crash_safety_test.cc
  DEPS pmf::server_lib
  LABELS integration)
target_compile_definitions(server_crash_safety_test PRIVATE
  PMF_SERVER_BINARY="$<TARGET_FILE:pmf-server>")
add_dependencies(server_crash_safety_test pmf-server)

# Every configurable limit exceeded through the real server (real models).
pmf_add_test(NAME server_limits_test
  SRCS limits_integration_test.cc
  DEPS pmf::server_lib opencv_imgcodecs opencv_imgproc
  LABELS integration)

# `pmf calibrate` (the real CLI) on real photos made into bad calibrations,
# against the real pmf-server binary, which then logs the profile it loads.
pmf_add_test(NAME server_calibrate_cli_test
  SRCS calibrate_cli_test.cc
  DEPS pmf::server_lib pmf::geometry opencv_imgcodecs opencv_imgproc
  LABELS integration)
target_compile_definitions(server_calibrate_cli_test PRIVATE
  PMF_SERVER_BINARY="$<TARGET_FILE:pmf-server>" PMF_CLIENT_BINARY="$<TARGET_FILE:pmf>")
add_dependencies(server_calibrate_cli_test pmf-server pmf)

# Keeping the pipeline warm between requests (real pose model).
pmf_add_test(NAME server_keep_warm_test
  SRCS keep_warm_test.cc
  DEPS pmf::server_lib
  LABELS model)

# The fleet's routing rule (issue 22, server/stream_route.h): a server with
# tracking.fleet_routing refuses calls naming a stream without its
# pmf-stream-id metadata; the real `pmf video` sends it. Real models, photos.
pmf_add_test(NAME server_fleet_routing_test
  SRCS fleet_routing_test.cc
  DEPS pmf::server_lib opencv_imgcodecs opencv_imgproc
  LABELS integration)
target_compile_definitions(server_fleet_routing_test PRIVATE PMF_CLIENT_BINARY="$<TARGET_FILE:pmf>")
add_dependencies(server_fleet_routing_test pmf)
