# pmf-console (issue 24, docs/console.md): the operator console, a web page
# served by a gRPC client of one pmf-server or of a fleet's load balancer.
# The pages (web/) are plain HTML, CSS and JavaScript, embedded into the
# binary at build time by embed_web.cmake.
set(web_dir ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(web_files ${web_dir}/index.html ${web_dir}/login.html ${web_dir}/console.css
  ${web_dir}/console.js)
set(web_cc ${CMAKE_CURRENT_BINARY_DIR}/web_assets_data.cc)
add_custom_command(OUTPUT ${web_cc}
  COMMAND ${CMAKE_COMMAND} -DOUT=${web_cc} "-DFILES=${web_files}" -DROOT=${web_dir}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${web_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  COMMENT "Embedding console/web into pmf-console"
  VERBATIM)

# Everything but main(), so the unit tests link the same code.
add_library(pmf_console STATIC
  access_guard.cc console_api.cc console_options.cc json_reply.cc stream_watcher.cc
  watched_streams.cc web_assets.cc ${web_cc})
add_library(pmf::console ALIAS pmf_console)
target_include_directories(pmf_console PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(pmf_console PUBLIC cxx_std_20)
target_link_libraries(pmf_console
  PUBLIC pmf::client_rpc pmf::core pmf::proto PkgConfig::HTTPLIB
  PRIVATE spdlog::spdlog absl::strings pmf_warnings)

add_executable(pmf-console main.cc)
target_link_libraries(pmf-console PRIVATE pmf::console spdlog::spdlog pmf_warnings)
