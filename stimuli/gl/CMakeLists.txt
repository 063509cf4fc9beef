# stimuli/gl (layer 5): the offscreen GL context. The backends are opened with dlopen at run
# time (gl_context.h), so only the headers of OSMesa and EGL are needed at build time.
plavis_add_library(NAME stimuli_gl
  SOURCES
    gl_context.cc
  DEPS plavis::core ${CMAKE_DL_LIBS})
