# modules/face_gallery's EmbeddingMatrix: each kernel against the float scan
# (synthetic rows; fast), and on real dlib descriptors of dlib's johns chips
# (the model; needs scripts/setup).
pmf_add_test(NAME embedding_matrix_test
  SRCS embedding_matrix_test.cc ../face_gallery/test_faces.cc
  DEPS pmf::face_gallery SQLite::SQLite3)
