# SIFT identification (paper 000 section 3). Fast tests on hand-made
# patterns: the threshold curve, eq. 2's greedy representatives, the matcher,
# model building, the identifier's memory and bad input, the model file.
# Synthetic 360-degree turns and test sequences of labelled clothing, shared
# with the server's following test and pmf-bench.
add_library(pmf_identify_testing STATIC synthetic_turn.cc)
target_include_directories(pmf_identify_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(pmf_identify_testing PUBLIC cxx_std_20)
target_link_libraries(pmf_identify_testing PUBLIC pmf::target_id opencv_imgcodecs PRIVATE pmf_warnings)
target_compile_definitions(pmf_identify_testing PUBLIC
  PMF_IDENTIFY_LABELS="${CMAKE_CURRENT_SOURCE_DIR}/labels/appearances.txt")

pmf_add_test(NAME identify_unit_test
  SRCS threshold_curve_test.cc representatives_test.cc sift_matcher_test.cc
       appearance_model_test.cc turn_builder_test.cc identifier_test.cc model_file_test.cc
       clothing_signature_test.cc
       test_patterns.cc
  DEPS pmf_identify_testing pmf::color)


# Real clothing from the test photos (labels/appearances.txt; needs
# scripts/setup) turned through 360 degrees: the acceptance matrices of the
# paper's Table 1 at 1.0-2.5 m, occlusion (Fig. 17), a real second photo,
# and the model file round trip. Prints the matrices.
pmf_add_test(NAME identify_photos_test
  SRCS acceptance_test.cc occlusion_test.cc photo_test.cc photo_fixtures.cc
  DEPS pmf_identify_testing
  LABELS model)
