# pmf_proto (alias pmf::proto): C++ messages and gRPC stubs of the pmf.v1 API,
# plus a client stub for the standard grpc.health.v1 protocol.
# Generated files land under ${PMF_PROTO_GEN_DIR} with the .proto's path, so
# code includes "pmf/v1/people_service.pb.h" / "pmf/v1/people_service.grpc.pb.h".
set(PMF_PROTO_FILES
  pmf/v1/common.proto
  pmf/v1/people.proto
  pmf/v1/people_service.proto
  pmf/v1/following.proto
  grpc/health/v1/health.proto)

set(PMF_PROTO_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${PMF_PROTO_GEN_DIR})

add_library(pmf_proto STATIC ${PMF_PROTO_FILES})
add_library(pmf::proto ALIAS pmf_proto)

protobuf_generate(TARGET pmf_proto
  LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${PMF_PROTO_GEN_DIR})
protobuf_generate(TARGET pmf_proto
  LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN protoc-gen-grpc=${GRPC_CPP_PLUGIN}
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${PMF_PROTO_GEN_DIR})

target_include_directories(pmf_proto PUBLIC ${PMF_PROTO_GEN_DIR})
target_compile_features(pmf_proto PUBLIC cxx_std_20)
target_link_libraries(pmf_proto PUBLIC protobuf::libprotobuf PkgConfig::GRPC)

# The .proto files themselves, for clients generated in other languages
# (the Python interop test runs grpc_python_plugin on this directory).
set(PMF_PROTO_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "Root of the pmf .proto files")

# Python stubs (build/python) for robot behaviours and examples/python, made
# with Debian's protoc + grpc_python_plugin (protobuf-compiler-grpc).
# grpc/health/v1/health.proto becomes the Python package grpc_health.v1 (the
# layout of grpcio-health-checking): a top-level package named "grpc" would
# shadow grpcio. The wire name /grpc.health.v1.Health/Check stays the same.
find_program(GRPC_PYTHON_PLUGIN grpc_python_plugin)
if(GRPC_PYTHON_PLUGIN)
  set(PMF_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "Generated Python stubs of pmf.v1")
  set(pmf_python_sources)
  set(pmf_python_outputs)
  foreach(proto ${PMF_PROTO_FILES})
    string(REPLACE "grpc/health/" "grpc_health/" python_proto ${proto})
    string(REGEX REPLACE "\\.proto$" "" stem ${python_proto})
    list(APPEND pmf_python_outputs ${PMF_PYTHON_DIR}/${stem}_pb2.py ${PMF_PYTHON_DIR}/${stem}_pb2_grpc.py)
    list(APPEND pmf_python_sources ${python_proto})
  endforeach()
  set(python_src ${CMAKE_CURRENT_BINARY_DIR}/python_src)
  add_custom_command(
    OUTPUT ${pmf_python_outputs}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${python_src}
    COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/pmf ${python_src}/pmf
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/grpc/health/v1/health.proto
            ${python_src}/grpc_health/v1/health.proto
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PMF_PYTHON_DIR}
    COMMAND protobuf::protoc -I${python_src} --python_out=${PMF_PYTHON_DIR}
            --grpc_out=${PMF_PYTHON_DIR} --plugin=protoc-gen-grpc=${GRPC_PYTHON_PLUGIN}
            ${pmf_python_sources}
    DEPENDS ${PMF_PROTO_FILES}
    COMMENT "Python stubs of pmf.v1 in ${PMF_PYTHON_DIR}"
    VERBATIM)
  add_custom_target(pmf_python_stubs ALL DEPENDS ${pmf_python_outputs})
else()
  message(STATUS "grpc_python_plugin not found: no Python stubs in build/python")
endif()
