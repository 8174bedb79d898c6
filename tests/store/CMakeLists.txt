# The shared store's test PostgreSQL server (issue 22): Debian's postgresql-15
# binaries started in a temp folder by the test itself, reached with libpqxx.
# Own label: each test starts a real server (~1-2 s).
pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx)
add_library(pmf_test_postgres STATIC postgres_server.cc)
target_include_directories(pmf_test_postgres PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pmf_test_postgres PUBLIC pmf::core PRIVATE pmf_warnings)
target_compile_features(pmf_test_postgres PUBLIC cxx_std_20)

pmf_add_test(NAME store_postgres_server_test
  SRCS postgres_server_test.cc
  DEPS pmf_test_postgres PkgConfig::PQXX
  LABELS postgres)
