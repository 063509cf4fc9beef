# experiment/store: participants, plans, responses and events in SQLite; the response log.
plavis_add_library(NAME experiment_store
  SOURCES
    sqlite.cc
    store.cc
  DEPS plavis::experiment_design PkgConfig::SQLITE3)
