# modules/face_gallery: embeddings, names, ids, the stores and the gallery,
# including a child process killed with SIGKILL (durability) and a raw scan of
# the store's files after ForgetFace.
#
# The gallery tests run on both stores (issue 22): compiled once, linked into
# identity_test (SQLite in the test temp dir, label unit) and into
# gallery_postgres_test (one real PostgreSQL per test process, label postgres).
pkg_check_modules(TEST_LIBPQ REQUIRED IMPORTED_TARGET libpq)

add_library(face_gallery_test_support OBJECT test_faces.cc test_stores.cc)
target_link_libraries(face_gallery_test_support
  PUBLIC pmf::face_gallery pmf_test_postgres SQLite::SQLite3 PkgConfig::TEST_LIBPQ GTest::gtest
  PRIVATE pmf_warnings)
target_compile_features(face_gallery_test_support PUBLIC cxx_std_20)

add_library(face_gallery_tests OBJECT
  gallery_test.cc gallery_durability_test.cc gallery_forget_test.cc gallery_concurrency_test.cc
  gallery_frame_test.cc gallery_activity_test.cc)
target_link_libraries(face_gallery_tests PUBLIC face_gallery_test_support PRIVATE pmf_warnings)

pmf_add_test(NAME identity_test
  SRCS embedding_test.cc identity_test.cc gallery_store_test.cc postgres_default_off.cc
  DEPS face_gallery_tests face_gallery_test_support)

# As pmf_add_test, with a prefix: the same test names as identity_test's.
add_executable(gallery_postgres_test postgres_default_on.cc)
target_link_libraries(gallery_postgres_test PRIVATE face_gallery_tests face_gallery_test_support
  GTest::gtest_main GTest::gmock pmf_warnings)
target_compile_features(gallery_postgres_test PRIVATE cxx_std_20)
set_target_properties(gallery_postgres_test PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
gtest_discover_tests(gallery_postgres_test
  TEST_PREFIX "postgres."
  PROPERTIES LABELS postgres
  DISCOVERY_TIMEOUT 60)

# GalleryStore's contract on SQLite and PostgreSQL, the fleet calls (change
# log, LISTEN/NOTIFY, pruning), an outage and a restart of the database.
pmf_add_test(NAME gallery_store_conformance_test
  SRCS gallery_store_conformance_test.cc postgres_gallery_store_test.cc postgres_store_disk_test.cc
       postgres_default_off.cc
  DEPS face_gallery_test_support
  LABELS postgres)
