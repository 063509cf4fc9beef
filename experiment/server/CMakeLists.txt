# experiment/server: the HTTP API, the page and the stimuli (cpp-httplib, Debian's compiled
# library: its pkg-config file carries the feature macros the library was built with).
plavis_add_library(NAME experiment_server
  SOURCES
    api.cc
    connection.cc
    server.cc
  DEPS plavis::experiment_store PkgConfig::HTTPLIB Threads::Threads)
# The participant page (experiment/web, written with the page's issue) is compiled in, whatever
# of it exists at configure time: key = its path under experiment/web.
set(PLAVIS_WEB_DIR ${PROJECT_SOURCE_DIR}/experiment/web)
file(GLOB_RECURSE PLAVIS_WEB_FILES CONFIGURE_DEPENDS ${PLAVIS_WEB_DIR}/*)
set(PLAVIS_WEB_ENTRIES "")
foreach(f ${PLAVIS_WEB_FILES})
  file(RELATIVE_PATH key ${PLAVIS_WEB_DIR} ${f})
  list(APPEND PLAVIS_WEB_ENTRIES "${key}=${f}")
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PLAVIS_WEB_DIR})
plavis_embed_files(TARGET plavis_experiment_server FUNCTION plavis::experiment::WebFile
  FILES ${PLAVIS_WEB_ENTRIES})
