# stimuli/render (layer 5): point-light, Gouraud and textured renderers on stimuli/gl.
file(GLOB PLAVIS_STIMULI_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
plavis_add_library(NAME stimuli_render
  SOURCES ${PLAVIS_STIMULI_RENDER_SOURCES}
  DEPS plavis::stimuli_gl plavis::tracker_model Eigen3::Eigen)
