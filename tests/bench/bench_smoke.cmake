# Runs pmf-bench and checks its output has every row of a list.
#   cmake -DBENCH=pmf-bench -DARGS="--peers|--runs|2" -DROWS=rows.txt -P bench_smoke.cmake
# ROWS: one row name per line as the bench prints it ("#" lines are comments).
# Fails when the bench exits non-zero (its output is shown) or a row is missing.
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND ${BENCH} ${args}
  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "pmf-bench ${args} exited with ${result}\n${out}\n${err}")
endif()
file(STRINGS ${ROWS} rows)
set(missing "")
foreach(row IN LISTS rows)
  if(row MATCHES "^#" OR row STREQUAL "")
    continue()
  endif()
  string(FIND "${out}" "${row}" at)
  if(at EQUAL -1)
    string(APPEND missing "\n  ${row}")
  endif()
endforeach()
if(missing)
  message(FATAL_ERROR "pmf-bench ${args} did not print these rows:${missing}\n--- its output:\n${out}")
endif()
message(STATUS "pmf-bench ${args}: exit 0, all rows of ${ROWS} printed")
