# corpora/speaker (layer 6): the embedded virtual speaker, its recording studio, its speech
# (libespeak-ng) and its video (rendered with stimuli/render).
file(GLOB PLAVIS_SPEAKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/speaker/*.cc)
if(PLAVIS_SPEAKER_SOURCES)
  set(PLAVIS_SPEAKER_DEPS plavis::tracker_model plavis::core PkgConfig::ESPEAK)
  foreach(dep corpora_labels stimuli_render stimuli_audio stimuli_av stimuli_set tracker_build
              tracker_fit)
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

# corpora/study (layer 9): the tracking study of thesis chapter 4 on the virtual speaker. It
# films the speaker (corpora/speaker), builds its appearance models (tracker/appearance), tracks
# (tracker/track) and evaluates (tracker/eval): above all four.
file(GLOB PLAVIS_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/study/*.cc)
if(PLAVIS_STUDY_SOURCES AND TARGET plavis_corpora_speaker AND TARGET plavis_tracker_track
   AND TARGET plavis_tracker_eval)
  plavis_add_library(NAME corpora_study
    SOURCES ${PLAVIS_STUDY_SOURCES}
    DEPS plavis::corpora_speaker plavis::tracker_track plavis::tracker_eval
         plavis::tracker_appearance plavis::tracker_build plavis::tracker_model plavis::analysis
         plavis::core Threads::Threads opencv_core opencv_imgcodecs)
endif()
