# pmf-record-turn (build/bin): a recorded 360-degree turn with depth, the
# input of `pmf target create` and follow_target.py --register
# (docs/following.md, "Recording a turn"): stereo calibration from chessboard
# pairs, a stereo recording -> turn folder, and a demonstration turn.
add_executable(pmf-record-turn record_turn_main.cc turn_dir.cc stereo_turn.cc)
target_link_libraries(pmf-record-turn PRIVATE pmf::follow pmf::core opencv_imgcodecs pmf_warnings)
target_compile_features(pmf-record-turn PRIVATE cxx_std_20)
# The demonstration turn is tests/target_id's synthetic turn (PMF_BUILD_TESTS).
if(TARGET pmf_identify_testing)
  target_sources(pmf-record-turn PRIVATE demo_turn.cc)
  target_link_libraries(pmf-record-turn PRIVATE pmf_identify_testing)
  target_compile_definitions(pmf-record-turn PRIVATE PMF_RECORD_TURN_DEMO=1)
else()
  target_compile_definitions(pmf-record-turn PRIVATE PMF_RECORD_TURN_DEMO=0)
endif()

# pmf-eval-following (build/bin): the SIFT identifier on the labelled walkers
# of vtest.avi (labels/vtest_walkers.txt), acceptance and false accepts per
# distance band for the tuning and the held-out half (docs/following.md).
add_executable(pmf-eval-following eval_following_main.cc)
target_link_libraries(pmf-eval-following PRIVATE pmf::following pmf::target_id pmf::core opencv_videoio
                      opencv_imgcodecs pmf_warnings)
target_compile_features(pmf-eval-following PRIVATE cxx_std_20)
target_compile_definitions(pmf-eval-following PRIVATE
  PMF_EVAL_LABELS="${CMAKE_CURRENT_SOURCE_DIR}/labels/vtest_walkers.txt"
  PMF_EVAL_PHOTO_LABELS="${PROJECT_SOURCE_DIR}/tests/target_id/labels/appearances.txt")

# pmf-eval-people (build/bin): the pose stages (whole frame, far-people tiles,
# second look) on the labelled people of vtest.avi (labels/vtest_people.txt):
# recall and false people for the tuning and the held-out half (docs/speed.md).
# The scoring is a library: tests/pipeline/people_found_test.cc asserts it.
add_library(pmf_people_found_eval STATIC people_found.cc)
target_include_directories(pmf_people_found_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pmf_people_found_eval PUBLIC pmf::pipeline pmf::pose PRIVATE opencv_videoio
                      pmf_warnings)
target_compile_features(pmf_people_found_eval PUBLIC cxx_std_20)
add_executable(pmf-eval-people eval_people_main.cc)
target_link_libraries(pmf-eval-people PRIVATE pmf_people_found_eval pmf::config pmf::core
                      pmf_warnings)
target_compile_features(pmf-eval-people PRIVATE cxx_std_20)
target_compile_definitions(pmf-eval-people PRIVATE
  PMF_EVAL_PEOPLE_LABELS="${CMAKE_CURRENT_SOURCE_DIR}/labels/vtest_people.txt")

# pmf-fleet-probe (build/bin): scripts/fleet-demo's measurements (issue 22):
# learn on one server -> recognised by the other, forget -> gone, the
# balancer's routing; one gRPC channel per server, so the latencies are the
# fleet's, not process start-up's.
add_executable(pmf-fleet-probe fleet_probe_main.cc)
target_link_libraries(pmf-fleet-probe PRIVATE pmf::proto PkgConfig::GRPC protobuf::libprotobuf
                      pmf_warnings)
target_compile_features(pmf-fleet-probe PRIVATE cxx_std_20)

# pmf-pose-precision (build/bin): the value ranges the pose network's int8
# precision quantizes with (--calibrate; scripts/setup runs it), and the
# network alone in float32 and int8 interleaved (--time;
# docs/pose-precision.md).
add_executable(pmf-pose-precision pose_precision_main.cc)
target_link_libraries(pmf-pose-precision PRIVATE pmf::pose pmf::nn pmf::core opencv_videoio
                      opencv_imgcodecs pmf_warnings)
target_compile_features(pmf-pose-precision PRIVATE cxx_std_20)
target_compile_definitions(pmf-pose-precision PRIVATE
  PMF_POSE_CALIBRATION_PHOTOS="${CMAKE_CURRENT_SOURCE_DIR}/labels/pose_calibration.txt")

# pmf-pose-layers (build/bin): the float32 pose network timed layer by layer,
# each layer compiled alone (docs/pose-network.md).
add_executable(pmf-pose-layers pose_layers_main.cc)
target_link_libraries(pmf-pose-layers PRIVATE pmf::nn pmf::core pmf_warnings)
target_compile_features(pmf-pose-layers PRIVATE cxx_std_20)
