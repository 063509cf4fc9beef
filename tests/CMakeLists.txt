add_library(plavis_test_main STATIC test_main.cc test_util.cc)
target_link_libraries(plavis_test_main PUBLIC GTest::gtest Eigen3::Eigen)
target_include_directories(plavis_test_main PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(plavis_test_main PUBLIC
  PLAVIS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  PLAVIS_BIN_PATH="$<TARGET_FILE:plavis>")

# Tests mirror the module folders; every *_test.cc of a folder goes into that folder's binary.
file(GLOB PLAVIS_CORE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cc)
plavis_add_test(NAME core_tests SOURCES ${PLAVIS_CORE_TESTS} DEPS plavis::core)

file(GLOB PLAVIS_ANALYSIS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/analysis/*_test.cc)
plavis_add_test(NAME analysis_tests SOURCES ${PLAVIS_ANALYSIS_TESTS} DEPS plavis::analysis)

file(GLOB PLAVIS_TRACKER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tracker/*_test.cc)
# tracker/appearance's tests (tests/tracker/appearance_*_test.cc) have their own binary below.
list(FILTER PLAVIS_TRACKER_TESTS EXCLUDE REGEX "/appearance_[^/]*_test\\.cc$")
plavis_add_test(NAME tracker_tests SOURCES ${PLAVIS_TRACKER_TESTS}
  DEPS plavis::tracker_model plavis::tracker_build plavis::tracker_track plavis::tracker_eval)
# The evaluation's command-line test runs `plavis evaluate`.
add_dependencies(tracker_tests plavis)

file(GLOB PLAVIS_SPEAKER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/speaker/*_test.cc)
plavis_add_test(NAME speaker_tests SOURCES ${PLAVIS_SPEAKER_TESTS}
  DEPS plavis::corpora_speaker plavis::tracker_build plavis::tracker_fit nlohmann_json::nlohmann_json)
add_dependencies(speaker_tests plavis)

# The appearance models (docs/APPEARANCE.md); its CLI test runs `plavis appearance build` on a
# session filmed by the virtual studio, so it may use the speaker module too.
file(GLOB PLAVIS_APPEARANCE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tracker/appearance_*_test.cc)
plavis_add_test(NAME tracker_appearance_tests SOURCES ${PLAVIS_APPEARANCE_TESTS}
  DEPS plavis::tracker_appearance plavis::corpora_speaker nlohmann_json::nlohmann_json)
add_dependencies(tracker_appearance_tests plavis)

# One test binary per module subfolder of the stimuli and the experiment: tests/<folder>/*_test.cc
# for the target plavis_<name>.
foreach(pair "corpora/labels:corpora_labels" "tracker/fit:tracker_fit" "stimuli/gl:stimuli_gl"
             "stimuli/render:stimuli_render" "stimuli/audio:stimuli_audio" "stimuli/av:stimuli_av"
             "stimuli/set:stimuli_set" "experiment/design:experiment_design"
             "experiment/store:experiment_store" "experiment/server:experiment_server"
             "experiment/simulate:experiment_simulate")
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 folder)
  list(GET pair 1 name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
  plavis_add_test(NAME ${name}_tests SOURCES ${sources}
    DEPS plavis::${name} nlohmann_json::nlohmann_json)
endforeach()

# The experiment server's tests also run `plavis serve` as a child process (fault test).
add_dependencies(experiment_server_tests plavis)
# The virtual participants are tested against an in-process server, and `plavis analyze log`.
target_link_libraries(experiment_simulate_tests PRIVATE plavis::experiment_server)
add_dependencies(experiment_simulate_tests plavis)

# End-to-end tests of the plavis executable (its outputs, exit codes and messages).
file(GLOB PLAVIS_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*_test.cc)
plavis_add_test(NAME cli_tests SOURCES ${PLAVIS_CLI_TESTS} DEPS plavis::analysis nlohmann_json::nlohmann_json)
add_dependencies(cli_tests plavis)

# The demo and the benchmarks in their --quick variants, so that CI runs the scripts of the
# README and docs/BENCHMARKS.md (the full benchmark is `bash run.sh bench`).
add_test(NAME demo_quick
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/demo.sh ${PROJECT_BINARY_DIR} --quick
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(demo_quick PROPERTIES ENVIRONMENT "PLAVIS_DEMO_OUT=${PROJECT_BINARY_DIR}/demo-quick")

# The participant page in Debian's chromium (playwright-core from npm) against `plavis serve`:
# scripts/browser-test.sh (api.test.js, session.test.js clicked through end to end, then
# page.test.js: four windows with touch and keyboard, an axe-core audit of every screen).
add_test(NAME browser_session
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/browser-test.sh ${PROJECT_BINARY_DIR}
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(browser_session PROPERTIES TIMEOUT 600)

# corpora/study (docs/TRACKING-STUDY.md): the tracking study of thesis chapter 4 and the robustness
# curves; their end-to-end tests run `plavis tracking study --quick` (about 2 minutes on 2 loaded
# cores) and `plavis tracking robustness --quick` (about 1.5 minutes with its material).
file(GLOB PLAVIS_STUDY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/study/*_test.cc)
plavis_add_test(NAME study_tests SOURCES ${PLAVIS_STUDY_TESTS}
  DEPS plavis::corpora_study nlohmann_json::nlohmann_json)
add_dependencies(study_tests plavis)

# The installed package (cmake/PlavisPackage.cmake): `cmake --install` into a fresh prefix, then
# a project outside the tree finds it with find_package(plavis) and links plavis::analysis.
set(PLAVIS_CONSUMER_SANITIZE_FLAGS "")
if(PLAVIS_SANITIZE)
  set(PLAVIS_CONSUMER_SANITIZE_FLAGS "-fsanitize=${PLAVIS_SANITIZE}")
endif()
add_test(NAME package_consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${PROJECT_BINARY_DIR}/package-test -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
    -DCXX=${CMAKE_CXX_COMPILER} -DSANITIZE_FLAGS=${PLAVIS_CONSUMER_SANITIZE_FLAGS}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/package/check_package.cmake)
set_tests_properties(package_consumer PROPERTIES TIMEOUT 600)
