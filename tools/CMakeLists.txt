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
