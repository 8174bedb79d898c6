# The registry and its text format: exact exposition text for known values.
pmf_add_test(NAME metrics_test
  SRCS registry_test.cc text_format_test.cc
  DEPS pmf::metrics
  LABELS unit)
