# stimuli/av: browser-playable MP4 (H.264 + AAC) and WebM (VP9 + Opus) through FFmpeg's libraries.
file(GLOB PLAVIS_STIMULI_AV_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
plavis_add_library(NAME stimuli_av SOURCES ${PLAVIS_STIMULI_AV_SOURCES}
  DEPS plavis::core PkgConfig::FFMPEG)
