pmf_add_test(NAME pose_unit_test
  SRCS decoder_test.cc far_people_test.cc letterbox_test.cc movenet_config_test.cc
  DEPS pmf::pose)

# Real photos through the real converted model (needs scripts/setup).
pmf_add_test(NAME pose_photos_test
  SRCS movenet_photos_test.cc photo_labels.cc
  DEPS pmf::pose opencv_imgcodecs
  LABELS model)
target_compile_definitions(pose_photos_test PRIVATE
  PMF_POSE_LABELS="${CMAKE_CURRENT_SOURCE_DIR}/labels/photos.txt")

# The XNNPACK backend's heads against the OpenCV dnn reference on a real photo.
pmf_add_test(NAME pose_backends_test
  SRCS xnnpack_network_test.cc
  DEPS pmf::pose opencv_imgcodecs
  LABELS model)

# The converter's semantics against a NumPy reference of TensorFlow's ops, on
# a small hand-made graph (Debian's python3-onnx, python3-numpy, python3-opencv).
add_test(NAME convert_movenet_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/convert_movenet_test.py
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(convert_movenet_test PROPERTIES
  LABELS unit
  ENVIRONMENT "PMF_SCRIPTS_DIR=${PROJECT_SOURCE_DIR}/scripts")
