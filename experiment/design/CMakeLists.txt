# experiment/design: experiment.json, the stimulus set's manifest, per-participant plans.
file(GLOB PLAVIS_EXPERIMENT_DESIGN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
plavis_add_library(NAME experiment_design SOURCES ${PLAVIS_EXPERIMENT_DESIGN_SOURCES}
  DEPS plavis::core nlohmann_json::nlohmann_json)
