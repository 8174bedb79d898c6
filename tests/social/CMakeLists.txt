# Head orientation: the pose solver and the mesh crop on synthetic faces
# (unit), and the face mesh network on a real photo (model).
pmf_add_test(NAME social_head_pose_test
  SRCS head_pose_test.cc
  DEPS pmf::social
  LABELS unit)

pmf_add_test(NAME social_face_mesh_test
  SRCS face_mesh_photo_test.cc
  DEPS pmf::social opencv_imgcodecs
  LABELS model)

# The face mesh converter's added ops against a NumPy reference of
# TensorFlow's, on a small hand-made graph (Debian's python3-onnx, -numpy,
# -opencv).
add_test(NAME convert_facemesh_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/convert_facemesh_test.py
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(convert_facemesh_test PROPERTIES
  LABELS unit
  ENVIRONMENT "PMF_SCRIPTS_DIR=${PROJECT_SOURCE_DIR}/scripts")
