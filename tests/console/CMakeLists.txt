# pmf-console (console/): unit tests of its parts and of its HTTP side over a
# real socket, and the browser test (headless Chromium against the real
# pmf-server and pmf-console binaries).
pmf_add_test(NAME console_test
  SRCS access_guard_test.cc console_options_test.cc watched_streams_test.cc web_assets_test.cc
       console_api_test.cc
  DEPS pmf::console absl::strings
  LABELS unit)
