# libFuzzer targets (-DPMF_BUILD_FUZZERS=ON with clang; scripts/fuzz runs
# them). Each target's checked-in seed corpus is corpus/<target>/, written by
# pmf-fuzz-seeds from the real test photos; ctest replays it (label fuzz), so
# the sanitizer suite covers every seed.

add_library(pmf_fuzz_harness STATIC rpc_harness.cc)
target_include_directories(pmf_fuzz_harness PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pmf_fuzz_harness PUBLIC pmf::server_lib PRIVATE pmf_warnings)

# The following fuzzer's real target model (seed_model.h), from the synthetic
# turns of tests/target_id.
add_library(pmf_fuzz_seed_model STATIC seed_model.cc)
target_link_libraries(pmf_fuzz_seed_model PUBLIC pmf_fuzz_harness PRIVATE pmf_identify_testing
                                                 opencv_imgcodecs pmf_warnings)
target_compile_definitions(pmf_fuzz_seed_model PRIVATE
  PMF_IDENTIFY_LABELS="${PROJECT_SOURCE_DIR}/tests/target_id/labels/appearances.txt")

function(pmf_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SRCS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} pmf_warnings)
  target_compile_features(${name} PRIVATE cxx_std_20)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  # Every seed once: given files (not a dir), libFuzzer runs each and stops.
  file(GLOB seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}/*)
  if(NOT seeds)
    message(WARNING "fuzz/corpus/${name}/ has no seeds (build-asan/bin/pmf-fuzz-seeds fuzz/corpus)")
    return()
  endif()
  add_test(NAME ${name}_seeds COMMAND ${name} -rss_limit_mb=6144 ${seeds})
  set_tests_properties(${name}_seeds PROPERTIES LABELS fuzz TIMEOUT 900)
endfunction()

pmf_add_fuzzer(image_decode_fuzzer SRCS image_decode_fuzzer.cc DEPS pmf::core)
pmf_add_fuzzer(people_rpcs_fuzzer SRCS people_rpcs_fuzzer.cc DEPS pmf_fuzz_harness)
pmf_add_fuzzer(following_rpcs_fuzzer SRCS following_rpcs_fuzzer.cc DEPS pmf_fuzz_seed_model)

# Writes the seed corpus (run by hand when the request formats change):
#   build-asan/bin/pmf-fuzz-seeds fuzz/corpus
add_executable(pmf-fuzz-seeds make_seeds.cc)
target_link_libraries(pmf-fuzz-seeds PRIVATE pmf_fuzz_harness opencv_imgcodecs opencv_imgproc
                                             opencv_videoio pmf_warnings)
