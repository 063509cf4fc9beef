# stimuli/gl (layer 5): the offscreen GL context. The backends are opened with dlopen at run
# time (gl_context.h), so only the headers of OSMesa and EGL are needed at build time.
file(GLOB PLAVIS_STIMULI_GL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
plavis_add_library(NAME stimuli_gl
  SOURCES ${PLAVIS_STIMULI_GL_SOURCES}
  DEPS plavis::core ${CMAKE_DL_LIBS})
