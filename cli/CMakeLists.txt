configure_file(plavis_version.h.in ${PROJECT_BINARY_DIR}/generated/plavis_version.h @ONLY)
if(PLAVIS_ANALYSIS_ONLY)
  # The analyze-only executable (see PLAVIS_ANALYSIS_ONLY in the top CMakeLists.txt): the same
  # main and the same `analyze` commands as the whole plavis, nothing else.
  add_executable(plavis main.cc analyze_command.cc)
  target_compile_definitions(plavis PRIVATE PLAVIS_CLI_ANALYSIS_ONLY)
  target_link_libraries(plavis PRIVATE plavis::analysis CLI11::CLI11)
  set(PLAVIS_EXECUTABLES plavis)
else()
  # Two executables. plavis-suite has every command and links the whole suite: with their own
  # dependencies, about 260 shared libraries (OpenCV's image codecs alone pull in GDAL and its
  # formats), whose loading and initialisation cost every run a fixed time before main().
  # plavis, the command users type, is the analyze-only executable: it runs `plavis analyze
  # ...` itself (core and analysis, five shared libraries) and hands every other command line
  # to plavis-suite (execv: the same process, arguments and environment). docs/ARCHITECTURE.md.
  add_executable(plavis_suite
    analyze_command.cc
    appearance_command.cc
    environment.cc
    evaluate_command.cc
    experiment_command.cc
    main.cc
    model_command.cc
    search_options.cc
    simulate_command.cc
    speaker_command.cc
    stimuli_command.cc
    study_command.cc
    track_command.cc)
  set_target_properties(plavis_suite PROPERTIES OUTPUT_NAME plavis-suite)
  target_link_libraries(plavis_suite PRIVATE plavis::analysis plavis::tracker_build
    plavis::tracker_fit plavis::tracker_eval plavis::tracker_appearance plavis::tracker_track
    plavis::corpora_study plavis::stimuli_set plavis::corpora_speaker plavis::experiment_server
    plavis::experiment_simulate CLI11::CLI11)
  install(TARGETS plavis_suite RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/plavis)
  add_executable(plavis main.cc analyze_command.cc)
  # Where plavis finds plavis-suite: beside itself (the build tree), else at this path from
  # its own folder (an installation: bin/ → libexec/plavis/).
  file(RELATIVE_PATH PLAVIS_SUITE_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR}
    ${CMAKE_INSTALL_FULL_LIBEXECDIR}/plavis)
  target_compile_definitions(plavis PRIVATE PLAVIS_CLI_FRONT
    PLAVIS_SUITE_FROM_BIN="${PLAVIS_SUITE_FROM_BIN}")
  target_link_libraries(plavis PRIVATE plavis::analysis CLI11::CLI11)
  add_dependencies(plavis plavis_suite)  # building plavis builds the whole command set
  set(PLAVIS_EXECUTABLES plavis plavis_suite)
endif()
install(TARGETS plavis RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(executable ${PLAVIS_EXECUTABLES})
  target_include_directories(${executable} PRIVATE ${PROJECT_SOURCE_DIR}
    ${PROJECT_BINARY_DIR}/generated)
  target_compile_options(${executable} PRIVATE ${PLAVIS_WARNINGS})
  plavis_embed_files(TARGET ${executable} FUNCTION plavis::cli::EmbeddedData FILES
    consonants-fr.tsv=${PROJECT_SOURCE_DIR}/corpora/data/consonants-fr.tsv
    thesis-table5.3-nil.tsv=${PROJECT_SOURCE_DIR}/corpora/data/thesis-table5.3-nil.tsv
    thesis-table5.3-natural.tsv=${PROJECT_SOURCE_DIR}/corpora/data/thesis-table5.3-natural.tsv
    thesis-table5.3-plf.tsv=${PROJECT_SOURCE_DIR}/corpora/data/thesis-table5.3-plf.tsv)
endforeach()
