# corpora/speaker (layer 6): the embedded virtual speaker, its recording studio, its speech
# (libespeak-ng) and its video (rendered with stimuli/render).
file(GLOB PLAVIS_SPEAKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/speaker/*.cc)
if(PLAVIS_SPEAKER_SOURCES)
  set(PLAVIS_SPEAKER_DEPS plavis::tracker_model plavis::core PkgConfig::ESPEAK)
  foreach(dep corpora_labels stimuli_render stimuli_audio stimuli_av stimuli_set tracker_fit)
    if(TARGET plavis_${dep})
      list(APPEND PLAVIS_SPEAKER_DEPS plavis::${dep})
    endif()
  endforeach()
  plavis_add_library(NAME corpora_speaker
    SOURCES ${PLAVIS_SPEAKER_SOURCES}
    DEPS ${PLAVIS_SPEAKER_DEPS})
endif()
if(TARGET plavis_corpora_speaker)
  # The thesis's 77 sentences (appendix), compiled in: `plavis speaker record --sentence N`.
  plavis_embed_files(TARGET plavis_corpora_speaker FUNCTION plavis::speaker::EmbeddedCorpus FILES
    sentences-fr.tsv=${CMAKE_CURRENT_SOURCE_DIR}/data/sentences-fr.tsv)
endif()
