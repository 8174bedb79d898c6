# Clothing colours (reference.md 3.5): shirt/trouser regions from keypoints,
# k-means in the HSV cone, nearest CSS colour name in CIELAB (CIEDE2000).
pmf_add_module(NAME color
  SRCS src/clothing.cc src/clothing_region.cc src/color_family.cc src/color_names.cc
       src/color_space.cc src/css_colors.cc src/dominant_colors.cc src/hue_kmeans.cc src/scene_light.cc src/skin.cc
  DEPS pmf::core opencv_core opencv_imgproc)
