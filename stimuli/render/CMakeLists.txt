# stimuli/render (layer 5): point-light, Gouraud and textured renderers on stimuli/gl.
plavis_add_library(NAME stimuli_render
  SOURCES
    gl_program.cc
    renderer.cc
    shaders.cc
  DEPS plavis::stimuli_gl plavis::tracker_model Eigen3::Eigen)
