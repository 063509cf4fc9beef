configure_file(plavis_version.h.in ${PROJECT_BINARY_DIR}/generated/plavis_version.h @ONLY)
if(PLAVIS_ANALYSIS_ONLY)
  # The analyze-only executable (see PLAVIS_ANALYSIS_ONLY in the top CMakeLists.txt): the same
  # main and the same `analyze` commands as the whole plavis, nothing else.
  add_executable(plavis main.cc analyze_command.cc)
  target_compile_definitions(plavis PRIVATE PLAVIS_CLI_ANALYSIS_ONLY)
  target_link_libraries(plavis PRIVATE plavis::analysis CLI11::CLI11)
else()
  file(GLOB PLAVIS_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  add_executable(plavis ${PLAVIS_CLI_SOURCES})
  target_link_libraries(plavis PRIVATE plavis::analysis plavis::tracker_build plavis::tracker_fit
    plavis::tracker_eval plavis::tracker_appearance plavis::tracker_track plavis::corpora_study
    plavis::stimuli_set plavis::corpora_speaker plavis::experiment_server
    plavis::experiment_simulate CLI11::CLI11)
endif()
target_include_directories(plavis PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_compile_options(plavis PRIVATE ${PLAVIS_WARNINGS})
install(TARGETS plavis RUNTIME DESTINATION bin)
plavis_embed_files(TARGET plavis FUNCTION plavis::cli::EmbeddedData FILES
  consonants-fr.tsv=${PROJECT_SOURCE_DIR}/corpora/data/consonants-fr.tsv
  thesis-table5.3-nil.tsv=${PROJECT_SOURCE_DIR}/corpora/data/thesis-table5.3-nil.tsv
  thesis-table5.3-natural.tsv=${PROJECT_SOURCE_DIR}/corpora/data/thesis-table5.3-natural.tsv
  thesis-table5.3-plf.tsv=${PROJECT_SOURCE_DIR}/corpora/data/thesis-table5.3-plf.tsv)
