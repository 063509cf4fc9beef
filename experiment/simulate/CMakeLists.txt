# experiment/simulate: virtual participants that answer through the experiment's HTTP API
# (docs/EXPERIMENT-SIMULATE.md), from the perceptual model of perceptual_model.h.
file(GLOB PLAVIS_EXPERIMENT_SIMULATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
plavis_add_library(NAME experiment_simulate SOURCES ${PLAVIS_EXPERIMENT_SIMULATE_SOURCES}
  DEPS plavis::core nlohmann_json::nlohmann_json PkgConfig::HTTPLIB Threads::Threads)
