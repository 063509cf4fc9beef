# corpora/labels (layer 3): phoneme labels (Praat TextGrid) and the corpus lists.
plavis_add_library(NAME corpora_labels
  SOURCES
    sampa.cc
    textgrid.cc
  DEPS plavis::core)
