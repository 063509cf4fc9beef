# corpora/speaker (layer 6): the embedded virtual speaker, its recording studio, its speech
# (libespeak-ng) and its video (rendered with stimuli/render).
plavis_add_library(NAME corpora_speaker
  SOURCES
    speaker/head_motion.cc
    speaker/head_shape.cc
    speaker/lip_model.cc
    speaker/phoneme_targets.cc
    speaker/recording_session.cc
    speaker/sentences.cc
    speaker/speaker_model.cc
    speaker/speaker_recordings.cc
    speaker/speaker_take.cc
    speaker/speaker_video.cc
    speaker/speech_audio.cc
    speaker/tracking_camera.cc
    speaker/utterance.cc
    speaker/virtual_speaker.cc
    speaker/virtual_speaker_articulation.cc
    speaker/virtual_speaker_mesh.cc
    speaker/virtual_speaker_points.cc
  DEPS plavis::tracker_model plavis::core PkgConfig::ESPEAK plavis::corpora_labels
       plavis::stimuli_render plavis::stimuli_audio plavis::stimuli_av plavis::stimuli_set
       plavis::tracker_build plavis::tracker_fit)
# The thesis's 77 sentences (appendix), compiled in: `plavis speaker record --sentence N`.
plavis_embed_files(TARGET plavis_corpora_speaker FUNCTION plavis::speaker::EmbeddedCorpus FILES
  sentences-fr.tsv=${CMAKE_CURRENT_SOURCE_DIR}/data/sentences-fr.tsv)

# corpora/study (layer 9): the tracking study of thesis chapter 4 on the virtual speaker. It
# films the speaker (corpora/speaker), builds its appearance models (tracker/appearance), tracks
# (tracker/track) and evaluates (tracker/eval): above all four.
plavis_add_library(NAME corpora_study
  SOURCES
    study/held_out_visemes.cc
    study/image_fitter.cc
    study/optimiser_comparison.cc
    study/optimiser_study.cc
    study/robustness.cc
    study/robustness_options.cc
    study/robustness_report.cc
    study/sentence_summary.cc
    study/sentence_takes.cc
    study/study_figures.cc
    study/study_material.cc
    study/study_options.cc
    study/study_parallel.cc
    study/study_paths.cc
    study/study_report.cc
    study/thesis_comparison.cc
    study/thesis_ranking.cc
    study/track_variant.cc
    study/tracking_study.cc
  DEPS plavis::corpora_speaker plavis::tracker_track plavis::tracker_eval
       plavis::tracker_appearance plavis::tracker_build plavis::tracker_model plavis::analysis
       plavis::core Threads::Threads opencv_core opencv_imgcodecs)
