# corpora/speaker (layer 6): the embedded virtual speaker, its recording studio, its speech
# (libespeak-ng) and its video (rendered with stimuli/render).
file(GLOB PLAVIS_SPEAKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/speaker/*.cc)
plavis_add_library(NAME corpora_speaker
  SOURCES ${PLAVIS_SPEAKER_SOURCES}
  DEPS plavis::tracker_model plavis::core PkgConfig::ESPEAK plavis::corpora_labels
       plavis::stimuli_render plavis::stimuli_audio plavis::stimuli_av plavis::stimuli_set
       plavis::tracker_build plavis::tracker_fit)
# The thesis's 77 sentences (appendix), compiled in: `plavis speaker record --sentence N`.
plavis_embed_files(TARGET plavis_corpora_speaker FUNCTION plavis::speaker::EmbeddedCorpus FILES
  sentences-fr.tsv=${CMAKE_CURRENT_SOURCE_DIR}/data/sentences-fr.tsv)

# corpora/study (layer 9): the tracking study of thesis chapter 4 on the virtual speaker. It
# films the speaker (corpora/speaker), builds its appearance models (tracker/appearance), tracks
# (tracker/track) and evaluates (tracker/eval): above all four.
file(GLOB PLAVIS_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/study/*.cc)
plavis_add_library(NAME corpora_study
  SOURCES ${PLAVIS_STUDY_SOURCES}
  DEPS plavis::corpora_speaker plavis::tracker_track plavis::tracker_eval
       plavis::tracker_appearance plavis::tracker_build plavis::tracker_model plavis::analysis
       plavis::core Threads::Threads opencv_core opencv_imgcodecs)
