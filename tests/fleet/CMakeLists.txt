# A fleet's galleries (issue 22): several Gallery objects over one real
# PostgreSQL, as several pmf-servers would be: changes reach the others,
# strangers learned twice are merged, a database that is down or pruned.
pmf_add_test(NAME gallery_fleet_test
  SRCS gallery_fleet_test.cc ${PROJECT_SOURCE_DIR}/tests/face_gallery/postgres_default_on.cc
  DEPS face_gallery_test_support
  LABELS postgres)

# Two real servers (real models) over one real PostgreSQL that is stopped
# under Analyze load and started again.
pmf_add_test(NAME fleet_outage_test
  SRCS fleet_outage_test.cc ${PROJECT_SOURCE_DIR}/tests/face_gallery/postgres_default_on.cc
  DEPS face_gallery_test_support pmf::server_lib opencv_imgcodecs opencv_imgproc
  LABELS postgres)

# Target models in the shared database: two store objects, create / list /
# load / delete across them, the database down and back.
pmf_add_test(NAME target_store_fleet_test
  SRCS target_store_fleet_test.cc ${PROJECT_SOURCE_DIR}/tests/target_id/test_patterns.cc
       ${PROJECT_SOURCE_DIR}/tests/face_gallery/postgres_default_on.cc
  DEPS face_gallery_test_support pmf::following pmf_identify_testing
  LABELS postgres)
target_include_directories(target_store_fleet_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/target_id)

# pmf-server --wipe on the shared store: identities and target models.
pmf_add_test(NAME wipe_shared_store_test
  SRCS wipe_shared_store_test.cc ${PROJECT_SOURCE_DIR}/tests/target_id/test_patterns.cc
       ${PROJECT_SOURCE_DIR}/tests/face_gallery/postgres_default_on.cc
  DEPS face_gallery_test_support pmf::server_lib pmf_identify_testing
  LABELS postgres)
target_include_directories(wipe_shared_store_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/target_id)
