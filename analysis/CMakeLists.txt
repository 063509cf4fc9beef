# The analysis layer needs only core (ARCHITECTURE.md): no GL, no video, no server.
file(GLOB PLAVIS_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
plavis_add_library(NAME analysis
  SOURCES ${PLAVIS_ANALYSIS_SOURCES}
  DEPS plavis::core Eigen3::Eigen Boost::headers)
