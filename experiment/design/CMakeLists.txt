# experiment/design: experiment.json, the stimulus set's manifest, per-participant plans.
plavis_add_library(NAME experiment_design
  SOURCES
    experiment_design.cc
    experiment_init.cc
  DEPS plavis::core nlohmann_json::nlohmann_json)
