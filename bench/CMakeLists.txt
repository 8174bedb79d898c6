# pmf-bench: medians and spreads of the pose stage and of a whole Analyze over
# loopback gRPC, on real photos. Speed targets live here, not in timed tests.
add_executable(pmf-bench pmf_bench.cc bench_stats.cc person_stages.cc face_stages.cc tracker_stage.cc)
target_link_libraries(pmf-bench PRIVATE
  pmf_server_lib pmf::pose pmf::geometry pmf::color pmf::face pmf::identity pmf::tracking opencv_imgcodecs opencv_videoio pmf_warnings)
target_compile_features(pmf-bench PRIVATE cxx_std_20)
