# pmf-server's config file, generic over the config structs: each struct
# names its keys in a VisitFields member template (config_fields.h); the
# reader (config_file) parses the JSON and sets what a file gives, the writer
# (config_writer) prints the effective config. JSON through protobuf's
# google.protobuf.Struct, the one JSON parser the project already links;
# nothing of gRPC or the pmf.v1 messages.
pmf_add_module(NAME config
  SRCS src/config_file.cc src/config_writer.cc
  DEPS pmf::core protobuf::libprotobuf
  PRIVATE_DEPS absl::strings)
