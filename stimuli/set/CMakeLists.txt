# stimuli/set: designs, the stimulus-set builder (mixing, McGurk alignment, cross-fade,
# decode-back checks, manifest) and videos of model trajectories.
plavis_add_library(NAME stimuli_set
  SOURCES
    build_audio.cc
    build_videos.cc
    builder.cc
    crossfade.cc
    job_pool.cc
    landmarks.cc
    manifest.cc
    model_video.cc
    set_checks.cc
    set_design.cc
  DEPS plavis::stimuli_audio plavis::stimuli_av plavis::stimuli_render plavis::corpora_labels
       plavis::tracker_model Threads::Threads)
