# stimuli/set: designs, the stimulus-set builder (mixing, McGurk alignment, cross-fade,
# decode-back checks, manifest) and videos of model trajectories.
file(GLOB PLAVIS_STIMULI_SET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
plavis_add_library(NAME stimuli_set SOURCES ${PLAVIS_STIMULI_SET_SOURCES}
  DEPS plavis::stimuli_audio plavis::stimuli_av plavis::stimuli_render plavis::corpora_labels
       plavis::tracker_model Threads::Threads)
