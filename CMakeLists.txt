cmake_minimum_required(VERSION 3.25)
project(pmf VERSION 0.1.0 LANGUAGES CXX)

# Binaries land in build/bin so scripts and tests find them in one place.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(PmfModule)

find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn calib3d features2d)
find_package(absl REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
# modules/nn: XNNPACK (cmake/FindXNNPACK.cmake) for the networks and the flat model
# file's CRC-32.
find_package(XNNPACK REQUIRED)
find_package(ZLIB REQUIRED)
# Face detection, landmarks and embeddings (modules/face); Debian's libdlib-dev.
find_package(dlib REQUIRED)
# The persistent face gallery (modules/face_gallery).
find_package(SQLite3 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian 12 ships gRPC's pkg-config files; its CMake config is incomplete.
pkg_check_modules(GRPC REQUIRED IMPORTED_TARGET grpc++)
# HTTP for pmf-server's /metrics and pmf-console (issue 24): Debian's cpp-httplib.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
find_library(GRPC_REFLECTION_LIB grpc++_reflection REQUIRED)

option(PMF_BUILD_TESTS "Build the test suite" ON)

# Sanitizer builds (scripts/test --sanitize): PMF_SANITIZE=address,undefined or
# thread instruments every target; the Debian libraries stay uninstrumented.
set(PMF_SANITIZE "" CACHE STRING "Sanitizers for -fsanitize=, e.g. address,undefined or thread")
if(PMF_SANITIZE)
  add_compile_options(-fsanitize=${PMF_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${PMF_SANITIZE})
endif()
# libFuzzer targets (fuzz/, scripts/fuzz): clang only. The libraries get
# libFuzzer's coverage hooks; only the fuzz binaries link its main().
option(PMF_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
if(PMF_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PMF_BUILD_FUZZERS needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT PMF_BUILD_TESTS)
    # The following fuzzer's target model comes from tests/target_id's synthetic turns.
    message(FATAL_ERROR "PMF_BUILD_FUZZERS needs PMF_BUILD_TESTS=ON")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# In dependency order: pipeline composes the stage modules; stream runs a
# camera stream's frames through the tracker after it, following composes
# pose, depth, SIFT identification and the controller; all need core.
foreach(module core config metrics nn pose geometry social color face postgres face_gallery tracking target_id
    follow pipeline stream following)
  add_subdirectory(modules/${module})
endforeach()
add_subdirectory(proto)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(console)

if(PMF_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
  add_subdirectory(tests)
endif()
# After tests/: the identify rows time the synthetic turns of tests/target_id,
# and pmf-record-turn's demonstration turn is one.
add_subdirectory(bench)
add_subdirectory(tools)
if(PMF_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
