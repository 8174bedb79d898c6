# pmf-bench: medians and spreads of the pose stage and of a whole Analyze over
# loopback gRPC, on real photos. Speed targets live here, not in timed tests.
add_executable(pmf-bench pmf_bench.cc bench_stats.cc person_stages.cc far_people_stage.cc face_stages.cc tracker_stage.cc social_stage.cc serving.cc
  stream_client.cc stream_threading.cc first_frames.cc turn_memory.cc peers.cc peers_onnxruntime.cc
  quiet_processes.cc watched_stream.cc)
target_link_libraries(pmf-bench PRIVATE
  pmf_server_lib pmf::stream pmf::pose pmf::geometry pmf::color pmf::face pmf::face_gallery pmf::tracking pmf::target_id opencv_imgcodecs opencv_videoio pmf_warnings)
target_compile_features(pmf-bench PRIVATE cxx_std_20)
# --peers runs onnxruntime through this script (peers_onnxruntime.h), read
# from the source tree so an edit needs no rebuild.
target_compile_definitions(pmf-bench PRIVATE
  PMF_BENCH_ORT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/peers/ort_pose.js")
# The identify rows time the synthetic turns of tests/target_id (PMF_BUILD_TESTS).
if(TARGET pmf_identify_testing)
  target_sources(pmf-bench PRIVATE identify_stage.cc)
  target_link_libraries(pmf-bench PRIVATE pmf_identify_testing)
  target_compile_definitions(pmf-bench PRIVATE PMF_BENCH_IDENTIFY=1)
else()
  target_compile_definitions(pmf-bench PRIVATE PMF_BENCH_IDENTIFY=0)
endif()
# The fleet gallery rows (--fleet-gallery) make their faces with the dlib-shaped
# descriptors of tests/face_gallery_matrix (PMF_BUILD_TESTS).
if(TARGET pmf_face_gallery_testing)
  target_sources(pmf-bench PRIVATE fleet_gallery.cc fleet_store.cc)
  target_link_libraries(pmf-bench PRIVATE pmf_face_gallery_testing)
  target_compile_definitions(pmf-bench PRIVATE PMF_BENCH_FLEET=1)
  # Start-up and learning over PostgreSQL need the shared store (issue 22) and
  # the tests' PostgreSQL server (tests/store); the fill is libpq's COPY.
  if(EXISTS ${PROJECT_SOURCE_DIR}/modules/face_gallery/include/pmf/face_gallery/postgres_gallery_store.h
     AND TARGET pmf_test_postgres)
    pkg_check_modules(BENCH_LIBPQ REQUIRED IMPORTED_TARGET libpq)
    target_link_libraries(pmf-bench PRIVATE pmf_test_postgres PkgConfig::BENCH_LIBPQ)
    target_compile_definitions(pmf-bench PRIVATE PMF_BENCH_FLEET_POSTGRES=1)
  else()
    target_compile_definitions(pmf-bench PRIVATE PMF_BENCH_FLEET_POSTGRES=0)
  endif()
else()
  target_compile_definitions(pmf-bench PRIVATE PMF_BENCH_FLEET=0)
endif()
