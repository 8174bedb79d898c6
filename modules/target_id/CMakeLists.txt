# SIFT target identification (paper 000 section 3, reference.md 3.8): the
# distance-dependent appearance model of a recorded turn, its file, and the
# identifier with memory of the previous frame's model image. The turn is
# built frame by frame (turn_builder), its kept crops PNG-compressed.
pmf_add_module(NAME target_id
  SRCS src/sift_matcher.cc src/threshold_curve.cc src/representatives.cc src/region.cc
       src/appearance_model.cc src/model_building.cc src/turn_builder.cc src/model_file.cc
       src/identifier.cc src/clothing_signature.cc
  DEPS pmf::core opencv_features2d opencv_calib3d opencv_imgproc opencv_imgcodecs
  PRIVATE_DEPS absl::strings)
