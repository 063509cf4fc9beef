# tracker/model (layer 4) and tracker/build (layer 5); fit/ and eval/ come with the tracker issue.
file(GLOB PLAVIS_TRACKER_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/model/*.cc)
plavis_add_library(NAME tracker_model
  SOURCES ${PLAVIS_TRACKER_MODEL_SOURCES}
  DEPS plavis::core Eigen3::Eigen PNG::PNG)

file(GLOB PLAVIS_TRACKER_BUILD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/build/*.cc)
if(PLAVIS_TRACKER_BUILD_SOURCES)
  plavis_add_library(NAME tracker_build
    SOURCES ${PLAVIS_TRACKER_BUILD_SOURCES}
    DEPS plavis::tracker_model plavis::analysis)
endif()
