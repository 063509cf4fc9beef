# The libFuzzer harnesses of every parser of outside input (docs/TESTING.md), one executable each.
#   - PLAVIS_FUZZ=ON (Clang; bash run.sh fuzz): fuzz_<name>, linked with libFuzzer.
#   - the ordinary test build: fuzz_replay_<name>, the same harness run once on every file of
#     its committed corpus (tests/fuzz/corpus/<name>: the seeds and every input that once found
#     a bug), as the ctest test fuzz_replay_<name>.
# The stimulus design's parser (stimuli/set/set_design.cc) needs only core and corpora/labels (its
# SAMPA) and the names of its options (container.cc, noise_kind.cc, level_policy.cc), and is
# compiled into its harness with them alone rather than linking stimuli_set with its OpenGL,
# FFmpeg and espeak dependencies.
set(PLAVIS_FUZZ_HARNESSES
  "response_log=plavis::analysis"
  "log_summary=plavis::analysis"
  "count_table=plavis::analysis"
  "textgrid=plavis::corpora_labels"
  "trajectory=plavis::tracker_model"
  "design_json=plavis::experiment_design,plavis::corpora_labels"
  "manifest=plavis::experiment_design"
  "server_request=plavis::experiment_server")
set(PLAVIS_FUZZ_TARGETS "")
foreach(pair ${PLAVIS_FUZZ_HARNESSES})
  string(REPLACE "=" ";" pair "${pair}")
  string(REPLACE "," ";" pair "${pair}")
  list(GET pair 0 name)
  list(SUBLIST pair 1 -1 dep)  # one library or several (a,b)
  set(sources ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzz.cc)
  if(name STREQUAL "design_json")
    list(APPEND sources ${PROJECT_SOURCE_DIR}/stimuli/set/set_design.cc
         ${PROJECT_SOURCE_DIR}/stimuli/av/container.cc
         ${PROJECT_SOURCE_DIR}/stimuli/audio/noise_kind.cc
         ${PROJECT_SOURCE_DIR}/stimuli/audio/level_policy.cc)
  endif()
  if(PLAVIS_FUZZ)
    set(target fuzz_${name})
    add_executable(${target} ${sources})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    set(target fuzz_replay_${name})
    add_executable(${target} ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cc)
    add_test(NAME ${target} COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(${target} PROPERTIES LABELS ${target})
  endif()
  target_link_libraries(${target} PRIVATE ${dep})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE
    PLAVIS_FUZZ_CONSONANTS_TSV="${PROJECT_SOURCE_DIR}/corpora/data/consonants-fr.tsv")
  target_compile_options(${target} PRIVATE ${PLAVIS_WARNINGS})
  list(APPEND PLAVIS_FUZZ_TARGETS ${target})
endforeach()
add_custom_target(plavis_fuzzers DEPENDS ${PLAVIS_FUZZ_TARGETS})
