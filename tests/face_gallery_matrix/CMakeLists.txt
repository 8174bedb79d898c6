# modules/face_gallery's EmbeddingMatrix: each kernel against the float scan
# (synthetic rows; fast), and on real dlib descriptors of dlib's johns chips
# (the model; needs scripts/setup).

# dlib-shaped synthetic descriptors, also for pmf-bench's fleet gallery rows.
add_library(pmf_face_gallery_testing INTERFACE)
target_include_directories(pmf_face_gallery_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pmf_face_gallery_testing INTERFACE pmf::face_gallery)

# RandomEmbedding and AtDistance of tests/face_gallery's support library
# (which needs a store default: SQLite's).
pmf_add_test(NAME embedding_matrix_test
  SRCS embedding_matrix_test.cc ../face_gallery/postgres_default_off.cc
  DEPS pmf_face_gallery_testing face_gallery_test_support)

pmf_add_test(NAME embedding_matrix_dlib_test
  SRCS embedding_matrix_dlib_test.cc
  DEPS pmf::face pmf::face_gallery pmf_face_gallery_testing opencv_imgcodecs opencv_imgproc
  LABELS model)
