# Bench smoke tests (issue 23): a few frames of pmf-bench's --serving and
# --peers runs, so the benchmark cannot rot. Each asserts that the bench
# exits 0 and prints every row listed next to it (names, not timings: speed
# targets live in the bench's own output, never in tests).
set(PMF_BENCH_SMOKE ${CMAKE_CURRENT_SOURCE_DIR}/bench_smoke.cmake)

# pmf_bench_smoke_test(NAME ROWS_FILE TIMEOUT_S ARGS...)
function(pmf_bench_smoke_test name rows timeout)
  string(REPLACE ";" "|" args "${ARGN}")  # one -D value; bench_smoke.cmake splits it again
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:pmf-bench> "-DARGS=${args}"
            -DROWS=${CMAKE_CURRENT_SOURCE_DIR}/${rows} -P ${PMF_BENCH_SMOKE})
  set_tests_properties(${name} PROPERTIES LABELS bench TIMEOUT ${timeout})
endfunction()

# A pmf-server process (next to pmf-bench), 10 vtest frames per stream, one
# pass over the photos; without the first-frame rows, whose idle waits take
# minutes. About 40-60 s on the 2-core dev machine.
pmf_bench_smoke_test(bench_serving_smoke serving_rows.txt 240
  --serving --runs 1 --stream-frames 10 --no-first-frames)
# Two runs per side per round: onnxruntime (scripts/setup's onnxruntime-node),
# dlib and pmf each start once. About 15-20 s.
pmf_bench_smoke_test(bench_peers_smoke peers_rows.txt 180 --peers --runs 2 --rounds 2)
