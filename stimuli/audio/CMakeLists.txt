# stimuli/audio (layer 5): WAV input/output, seeded noise, active speech, mixing at an exact SNR.
file(GLOB PLAVIS_STIMULI_AUDIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
plavis_add_library(NAME stimuli_audio SOURCES ${PLAVIS_STIMULI_AUDIO_SOURCES}
  DEPS plavis::corpora_labels plavis::core PkgConfig::SNDFILE)
