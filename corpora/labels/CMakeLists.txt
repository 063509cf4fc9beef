# corpora/labels (layer 3): phoneme labels (Praat TextGrid) and the corpus lists.
file(GLOB PLAVIS_CORPORA_LABELS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
plavis_add_library(NAME corpora_labels SOURCES ${PLAVIS_CORPORA_LABELS_SOURCES}
  DEPS plavis::core)
