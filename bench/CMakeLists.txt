find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: bench/ skipped")
  return()
endif()
add_executable(analysis_bench analysis_bench.cc)
target_link_libraries(analysis_bench PRIVATE plavis::analysis benchmark::benchmark)
target_include_directories(analysis_bench PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(analysis_bench PRIVATE PLAVIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The benchmark script in its --quick variant runs with the tests (the full run: bash run.sh bench).
if(PLAVIS_BUILD_TESTS)
  add_test(NAME bench_quick
    COMMAND bash ${PROJECT_SOURCE_DIR}/bench/run_benchmarks.sh ${PROJECT_BINARY_DIR} --quick
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(bench_quick PROPERTIES ENVIRONMENT "PLAVIS_BENCH_DIR=${PROJECT_BINARY_DIR}/bench-quick")
endif()

add_executable(stimuli_bench stimuli_bench.cc)
target_link_libraries(stimuli_bench PRIVATE plavis::stimuli_set plavis::corpora_speaker
  plavis::tracker_build benchmark::benchmark)
target_include_directories(stimuli_bench PRIVATE ${PROJECT_SOURCE_DIR})

# The appearance models' per-frame and per-evaluation pieces (docs/APPEARANCE.md).
add_executable(appearance_bench appearance_bench.cc)
target_link_libraries(appearance_bench PRIVATE plavis::tracker_track plavis::corpora_speaker
  plavis::tracker_build benchmark::benchmark)
target_include_directories(appearance_bench PRIVATE ${PROJECT_SOURCE_DIR})
