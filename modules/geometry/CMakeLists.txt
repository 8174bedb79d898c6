# Position on the floor, posture and arm gestures from one person's keypoints.
pmf_add_module(NAME geometry
  SRCS src/limbs.cc
       src/camera.cc
       src/calibration_profile.cc
       src/calibration.cc
       src/default_profile.cc
       src/position.cc
       src/posture.cc
       src/gesture.cc
       src/stature.cc
       src/ground_contact.cc
       src/distance_fusion.cc
       src/floor_fit.cc
  DEPS pmf::core
  PRIVATE_DEPS absl::strings)
