# experiment/store: participants, plans, responses and events in SQLite; the response log.
file(GLOB PLAVIS_EXPERIMENT_STORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
plavis_add_library(NAME experiment_store SOURCES ${PLAVIS_EXPERIMENT_STORE_SOURCES}
  DEPS plavis::experiment_design PkgConfig::SQLITE3)
