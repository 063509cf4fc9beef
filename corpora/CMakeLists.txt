# corpora/speaker (layer 6): the embedded virtual speaker and its recording studio.
file(GLOB PLAVIS_SPEAKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/speaker/*.cc)
if(PLAVIS_SPEAKER_SOURCES)
  plavis_add_library(NAME corpora_speaker
    SOURCES ${PLAVIS_SPEAKER_SOURCES}
    DEPS plavis::tracker_model plavis::core)
endif()
