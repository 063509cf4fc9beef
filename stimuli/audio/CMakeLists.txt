# stimuli/audio (layer 5): WAV input/output, seeded noise, active speech, mixing at an exact SNR.
plavis_add_library(NAME stimuli_audio
  SOURCES
    activity.cc
    audio.cc
    delivered_snr.cc
    level_policy.cc
    mix.cc
    noise.cc
    noise_kind.cc
  DEPS plavis::corpora_labels plavis::core PkgConfig::SNDFILE)
