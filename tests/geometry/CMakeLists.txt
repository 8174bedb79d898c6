# Position half of modules/geometry: camera, profiles, default profile,
# position, BuildProfile; the skeletons are projected through the pinhole.
pmf_add_test(NAME geometry_position_test
  SRCS limbs_test.cc camera_test.cc calibration_profile_test.cc calibration_test.cc
       default_profile_test.cc position_test.cc position_noise_test.cc ground_contact_test.cc
       distance_fusion_test.cc position_fusion_test.cc floor_fit_test.cc projected_skeleton.cc
  DEPS pmf::geometry)
target_compile_definitions(geometry_position_test PRIVATE
  PMF_GEOMETRY_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

# Posture and arm gestures from hand-built skeletons.
pmf_add_test(NAME geometry_body_test
  SRCS posture_test.cc gesture_test.cc stature_test.cc projected_skeleton.cc
  DEPS pmf::geometry)

# `pmf calibrate` without gRPC: a fake Analyze returns projected skeletons.
pmf_add_test(NAME geometry_calibrate_command_test
  SRCS calibrate_command_test.cc projected_skeleton.cc
  DEPS pmf::client_calibrate pmf::geometry)
