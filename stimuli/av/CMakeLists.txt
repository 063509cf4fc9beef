# stimuli/av: browser-playable MP4 (H.264 + AAC) and WebM (VP9 + Opus) through FFmpeg's libraries.
plavis_add_library(NAME stimuli_av
  SOURCES
    container.cc
    decode_back.cc
    libav.cc
    stimulus_writer.cc
    video_encoder.cc
  DEPS plavis::core PkgConfig::FFMPEG)
