# modules/face_gallery: embeddings, names, ids, the SQLite store and the gallery,
# including a child process killed with SIGKILL (durability) and a raw scan of
# the files after ForgetFace. All fast: the files live in the test temp dir.
pmf_add_test(NAME identity_test
  SRCS embedding_test.cc identity_test.cc gallery_store_test.cc gallery_test.cc
       gallery_durability_test.cc gallery_forget_test.cc gallery_concurrency_test.cc
       gallery_frame_test.cc
       test_faces.cc
  DEPS pmf::face_gallery SQLite::SQLite3)
