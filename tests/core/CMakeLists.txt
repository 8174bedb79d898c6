pmf_add_test(NAME core_test
  SRCS image_test.cc person_test.cc uuid_test.cc
  DEPS pmf::core opencv_imgcodecs
  LABELS unit)
