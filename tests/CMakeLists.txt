add_library(plavis_test_main STATIC test_main.cc test_util.cc)
target_link_libraries(plavis_test_main PUBLIC GTest::gtest Eigen3::Eigen)
target_include_directories(plavis_test_main PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(plavis_test_main PUBLIC
  PLAVIS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  PLAVIS_BIN_PATH="$<TARGET_FILE:plavis>")

# Tests mirror the module folders: the tests of a folder, listed, make that folder's binary.
plavis_add_test(NAME core_tests
  SOURCES
    core/atomic_output_test.cc
    core/image_test.cc
    core/json_fields_test.cc
    core/random_test.cc
    core/text_test.cc
  DEPS plavis::core)

plavis_add_test(NAME analysis_tests
  SOURCES
    analysis/bootstrap_test.cc
    analysis/confusion_test.cc
    analysis/features_test.cc
    analysis/hclust_test.cc
    analysis/json_text_test.cc
    analysis/measures_test.cc
    analysis/order_statistics_test.cc
    analysis/paired_r_test.cc
    analysis/pairing_test.cc
    analysis/plot_test.cc
    analysis/report_test.cc
    analysis/response_log_test.cc
    analysis/stat_tests_test.cc
    analysis/synthetic_log_test.cc
  DEPS plavis::analysis)

# tracker/appearance's tests (tests/tracker/appearance_*_test.cc) have their own binary below.
plavis_add_test(NAME tracker_tests
  SOURCES
    tracker/calibration_test.cc
    tracker/camera_test.cc
    tracker/eval_centres_test.cc
    tracker/eval_cli_test.cc
    tracker/eval_evaluation_test.cc
    tracker/eval_lips_test.cc
    tracker/face_mesh_test.cc
    tracker/frame_perturbation_test.cc
    tracker/frame_source_test.cc
    tracker/guided_pca_test.cc
    tracker/levenberg_marquardt_test.cc
    tracker/minpack_lm_test.cc
    tracker/nelder_mead_test.cc
    tracker/penalty_test.cc
    tracker/pose_prior_test.cc
    tracker/preview_test.cc
    tracker/rigid_fit_test.cc
    tracker/shape_model_test.cc
    tracker/track_cost_test.cc
    tracker/track_residuals_test.cc
    tracker/track_search_test.cc
    tracker/trajectory_test.cc
    tracker/triangulation_test.cc
  DEPS plavis::tracker_model plavis::tracker_build plavis::tracker_track plavis::tracker_eval)
# The evaluation's command-line test runs `plavis evaluate`.
add_dependencies(tracker_tests plavis)

plavis_add_test(NAME speaker_tests
  SOURCES
    speaker/head_motion_test.cc
    speaker/model_build_test.cc
    speaker/phoneme_targets_test.cc
    speaker/sentences_test.cc
    speaker/speaker_model_test.cc
    speaker/speaker_take_test.cc
    speaker/speaker_video_test.cc
    speaker/speech_audio_test.cc
    speaker/tracking_camera_test.cc
    speaker/utterance_test.cc
    speaker/virtual_speaker_test.cc
  DEPS plavis::corpora_speaker plavis::tracker_build plavis::tracker_fit nlohmann_json::nlohmann_json)
add_dependencies(speaker_tests plavis)

# The appearance models (docs/APPEARANCE.md); its CLI test runs `plavis appearance build` on a
# session filmed by the virtual studio, so it may use the speaker module too.
plavis_add_test(NAME tracker_appearance_tests
  SOURCES
    tracker/appearance_cli_test.cc
    tracker/appearance_filters_test.cc
    tracker/appearance_model_test.cc
    tracker/appearance_regression_test.cc
    tracker/appearance_statistics_test.cc
    tracker/appearance_texture_test.cc
  DEPS plavis::tracker_appearance plavis::corpora_speaker nlohmann_json::nlohmann_json)
add_dependencies(tracker_appearance_tests plavis)

# One test binary per module subfolder of the stimuli and the experiment (and corpora/labels,
# tracker/fit): the tests of tests/<folder>/ against the target plavis_<name>.
plavis_add_test(NAME corpora_labels_tests
  SOURCES
    corpora/labels/sampa_test.cc
    corpora/labels/textgrid_test.cc
  DEPS plavis::corpora_labels nlohmann_json::nlohmann_json)
plavis_add_test(NAME tracker_fit_tests
  SOURCES
    tracker/fit/ground_truth_test.cc
    tracker/fit/inversion_test.cc
  DEPS plavis::tracker_fit nlohmann_json::nlohmann_json)
plavis_add_test(NAME stimuli_gl_tests
  SOURCES
    stimuli/gl/gl_context_test.cc
  DEPS plavis::stimuli_gl nlohmann_json::nlohmann_json)
plavis_add_test(NAME stimuli_render_tests
  SOURCES
    stimuli/render/renderer_test.cc
  DEPS plavis::stimuli_render nlohmann_json::nlohmann_json)
plavis_add_test(NAME stimuli_audio_tests
  SOURCES
    stimuli/audio/activity_test.cc
    stimuli/audio/audio_test.cc
    stimuli/audio/delivered_snr_test.cc
    stimuli/audio/level_policy_test.cc
    stimuli/audio/mix_test.cc
    stimuli/audio/noise_kind_test.cc
    stimuli/audio/noise_test.cc
  DEPS plavis::stimuli_audio nlohmann_json::nlohmann_json)
plavis_add_test(NAME stimuli_av_tests
  SOURCES
    stimuli/av/av_throughput_test.cc
    stimuli/av/container_test.cc
    stimuli/av/decode_back_test.cc
    stimuli/av/delivered_audio_test.cc
    stimuli/av/stimulus_writer_test.cc
    stimuli/av/video_encoder_test.cc
  DEPS plavis::stimuli_av nlohmann_json::nlohmann_json)
plavis_add_test(NAME stimuli_set_tests
  SOURCES
    stimuli/set/builder_test.cc
    stimuli/set/crossfade_test.cc
    stimuli/set/job_pool_test.cc
    stimuli/set/manifest_test.cc
    stimuli/set/model_video_test.cc
    stimuli/set/set_checks_test.cc
    stimuli/set/set_design_test.cc
  DEPS plavis::stimuli_set nlohmann_json::nlohmann_json)
plavis_add_test(NAME experiment_design_tests
  SOURCES
    experiment/design/experiment_design_test.cc
    experiment/design/experiment_init_test.cc
  DEPS plavis::experiment_design nlohmann_json::nlohmann_json)
plavis_add_test(NAME experiment_store_tests
  SOURCES
    experiment/store/store_test.cc
  DEPS plavis::experiment_store nlohmann_json::nlohmann_json)
plavis_add_test(NAME experiment_server_tests
  SOURCES
    experiment/server/api_test.cc
    experiment/server/serve_process_test.cc
    experiment/server/server_test.cc
  DEPS plavis::experiment_server nlohmann_json::nlohmann_json)
plavis_add_test(NAME experiment_simulate_tests
  SOURCES
    experiment/simulate/simulate_test.cc
  DEPS plavis::experiment_simulate nlohmann_json::nlohmann_json)

# The experiment server's tests also run `plavis serve` as a child process (fault test).
add_dependencies(experiment_server_tests plavis)
# The virtual participants are tested against an in-process server, and `plavis analyze log`.
target_link_libraries(experiment_simulate_tests PRIVATE plavis::experiment_server)
add_dependencies(experiment_simulate_tests plavis)

# End-to-end tests of the plavis executable (its outputs, exit codes and messages).
plavis_add_test(NAME cli_tests
  SOURCES
    cli/analyze_test.cc
    cli/environment_test.cc
    cli/front_test.cc
    cli/stimuli_test.cc
    cli/summary_keys_test.cc
    cli/track_test.cc
    cli/version_test.cc
  DEPS plavis::analysis nlohmann_json::nlohmann_json)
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
plavis_add_test(NAME study_tests
  SOURCES
    study/optimiser_comparison_test.cc
    study/optimiser_study_test.cc
    study/robustness_options_test.cc
    study/robustness_test.cc
    study/sentence_summary_test.cc
    study/study_options_test.cc
    study/thesis_comparison_test.cc
    study/tracking_study_test.cc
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
