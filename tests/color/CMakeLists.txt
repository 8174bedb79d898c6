pmf_add_test(NAME color_unit_test
  SRCS achromatic_rule_test.cc clothing_region_test.cc clothing_test.cc color_family_test.cc
       color_names_test.cc color_space_test.cc dominant_colors_test.cc hue_kmeans_test.cc
       scene_light_test.cc skin_test.cc synthetic_patch.cc
  DEPS pmf::color)
