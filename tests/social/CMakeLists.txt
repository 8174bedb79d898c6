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
