# Integration tests: the real server, real models, real images (label "integration").

# --- Python interop (python_interop_test.py) -------------------------------
# A client generated at test time from proto/ with Debian's Python gRPC
# (python3-grpcio + grpc_python_plugin) calls health and Analyze on the real
# build/bin/pmf-server. Debian's interpreter on purpose: a python3 earlier on
# PATH (pyenv, venv) has no python3-grpcio.
add_test(NAME integration.python_interop
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_interop_test.py)
set_tests_properties(integration.python_interop PROPERTIES
  LABELS integration
  TIMEOUT 300
  ENVIRONMENT "PMF_SERVER_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/pmf-server;PMF_PROTO_DIR=${CMAKE_SOURCE_DIR}/proto")

# --- The robot-behaviour examples (examples/python/test_examples.py) --------
# Each example run as a subprocess against the real server on real photos,
# its printout checked against examples/python/labels.txt. The wheelchair
# example's recorded turn comes from pmf-record-turn demo (tools/).
if(TARGET pmf_python_stubs)
  add_test(NAME integration.python_examples
    COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/examples/python/test_examples.py)
  set_tests_properties(integration.python_examples PROPERTIES
    LABELS integration
    TIMEOUT 900
    ENVIRONMENT "PMF_SERVER_BIN=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/pmf-server;PMF_RECORD_TURN_BIN=$<TARGET_FILE:pmf-record-turn>;PMF_PYTHON_DIR=${PMF_PYTHON_DIR}")
endif()

# --- docs/api.md lists every RPC, message, field and enum value of proto/ ---
add_test(NAME docs.api_reference
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/check_api_docs.py
          ${CMAKE_SOURCE_DIR}/proto ${CMAKE_SOURCE_DIR}/docs/api.md)
set_tests_properties(docs.api_reference PROPERTIES LABELS unit TIMEOUT 60)

# --- docker/: the Dockerfile and compose files pass the linters -------------
# (scripts/lint-docker: hadolint's rules via dockerlinter, Docker's parser,
# docker-compose config; no Docker engine needed). Exit 2 = a linter missing:
# run scripts/setup.
add_test(NAME lint.docker COMMAND ${CMAKE_SOURCE_DIR}/scripts/lint-docker)
set_tests_properties(lint.docker PROPERTIES LABELS lint TIMEOUT 120)

# --- scripts/fleet-demo: the fleet on this machine (issue 22) -------------
# A real PostgreSQL 15, two pmf-servers sharing it (store.url), Debian's nginx
# as balancer (scripts/setup unpacks it); learn on A -> recognised by B,
# forget on B -> gone on A, and one stream's calls through the balancer on one
# server. Fails on any step that fails or takes over 5 s; prints the medians.
add_test(NAME fleet.demo COMMAND ${CMAKE_SOURCE_DIR}/scripts/fleet-demo --rounds 3)
set_tests_properties(fleet.demo PROPERTIES
  LABELS postgres
  TIMEOUT 300
  ENVIRONMENT "PMF_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
