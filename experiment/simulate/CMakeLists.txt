# experiment/simulate: virtual participants that answer through the experiment's HTTP API
# (docs/EXPERIMENT-SIMULATE.md), from the perceptual model of perceptual_model.h.
plavis_add_library(NAME experiment_simulate
  SOURCES
    perceptual_model.cc
    simulate.cc
  DEPS plavis::core nlohmann_json::nlohmann_json PkgConfig::HTTPLIB Threads::Threads)
