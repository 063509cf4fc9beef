#pragma once
// A headless, offscreen OpenGL context with two interchangeable backends (brief "stimuli/gl"):
// OSMesa (Debian 12 Mesa: llvmpipe, GL 4.5) and EGL surfaceless (EGL_MESA_platform_surfaceless,
// GL core into a framebuffer object; Mesa 25.1 removed OSMesa). Both backends are loaded with
// dlopen and every GL entry point is fetched through OSMesaGetProcAddress / eglGetProcAddress
// into one table, so one binary never links libOSMesa and libGL/libEGL together (their gl*
// symbols would clash) and the same renderer code runs on either. Both render into a framebuffer
// object (RGBA8 + depth 24), so they behave identically.

#include <GL/glcorearb.h>

#include <memory>
#include <string>
#include <string_view>

#include "core/image.h"

namespace plavis::stimuli {

/// Which implementation creates the context. kAuto means the process's preferred backend
/// (SetPreferredGlBackend; the plavis command sets it from the environment variable PLAVIS_GL),
/// and without one EGL surfaceless first, then OSMesa.
enum class GlBackend { kAuto, kOsMesa, kEgl };

/// "osmesa" → kOsMesa, "egl" → kEgl, "" → kAuto; anything else is an InputError that names
/// `what` (e.g. "environment variable PLAVIS_GL") and the choices.
GlBackend ParseGlBackend(std::string_view choice, std::string_view what);

/// The backend that kAuto means in this process from now on (kAuto again: EGL, then OSMesa).
void SetPreferredGlBackend(GlBackend backend);

/// The GL functions the renderers use (GL 3.3 core), fetched from the backend's
/// GetProcAddress. The X-macro lists them once (name, PFN type suffix).
#define PLAVIS_GL_FUNCTIONS(X)                          \
  X(ActiveTexture, ACTIVETEXTURE)                       \
  X(AttachShader, ATTACHSHADER)                         \
  X(BindBuffer, BINDBUFFER)                             \
  X(BindFramebuffer, BINDFRAMEBUFFER)                   \
  X(BindRenderbuffer, BINDRENDERBUFFER)                 \
  X(BindTexture, BINDTEXTURE)                           \
  X(BindVertexArray, BINDVERTEXARRAY)                   \
  X(BlendFunc, BLENDFUNC)                               \
  X(BufferData, BUFFERDATA)                             \
  X(BufferSubData, BUFFERSUBDATA)                       \
  X(CheckFramebufferStatus, CHECKFRAMEBUFFERSTATUS)     \
  X(Clear, CLEAR)                                       \
  X(ClearColor, CLEARCOLOR)                             \
  X(ClearDepth, CLEARDEPTH)                             \
  X(ColorMask, COLORMASK)                               \
  X(CompileShader, COMPILESHADER)                       \
  X(CreateProgram, CREATEPROGRAM)                       \
  X(CreateShader, CREATESHADER)                         \
  X(CullFace, CULLFACE)                                 \
  X(DeleteBuffers, DELETEBUFFERS)                       \
  X(DeleteFramebuffers, DELETEFRAMEBUFFERS)             \
  X(DeleteProgram, DELETEPROGRAM)                       \
  X(DeleteRenderbuffers, DELETERENDERBUFFERS)           \
  X(DeleteShader, DELETESHADER)                         \
  X(DeleteTextures, DELETETEXTURES)                     \
  X(DeleteVertexArrays, DELETEVERTEXARRAYS)             \
  X(DepthFunc, DEPTHFUNC)                               \
  X(DepthMask, DEPTHMASK)                               \
  X(Disable, DISABLE)                                   \
  X(DisableVertexAttribArray, DISABLEVERTEXATTRIBARRAY) \
  X(DrawArrays, DRAWARRAYS)                             \
  X(DrawElements, DRAWELEMENTS)                         \
  X(Enable, ENABLE)                                     \
  X(EnableVertexAttribArray, ENABLEVERTEXATTRIBARRAY)   \
  X(Finish, FINISH)                                     \
  X(FramebufferRenderbuffer, FRAMEBUFFERRENDERBUFFER)   \
  X(GenBuffers, GENBUFFERS)                             \
  X(GenFramebuffers, GENFRAMEBUFFERS)                   \
  X(GenRenderbuffers, GENRENDERBUFFERS)                 \
  X(GenTextures, GENTEXTURES)                           \
  X(GenVertexArrays, GENVERTEXARRAYS)                   \
  X(GenerateMipmap, GENERATEMIPMAP)                     \
  X(GetError, GETERROR)                                 \
  X(GetProgramInfoLog, GETPROGRAMINFOLOG)               \
  X(GetProgramiv, GETPROGRAMIV)                         \
  X(GetShaderInfoLog, GETSHADERINFOLOG)                 \
  X(GetShaderiv, GETSHADERIV)                           \
  X(GetString, GETSTRING)                               \
  X(GetUniformLocation, GETUNIFORMLOCATION)             \
  X(LinkProgram, LINKPROGRAM)                           \
  X(PixelStorei, PIXELSTOREI)                           \
  X(ReadPixels, READPIXELS)                             \
  X(RenderbufferStorage, RENDERBUFFERSTORAGE)           \
  X(ShaderSource, SHADERSOURCE)                         \
  X(TexImage2D, TEXIMAGE2D)                             \
  X(TexParameteri, TEXPARAMETERI)                       \
  X(Uniform1f, UNIFORM1F)                               \
  X(Uniform1i, UNIFORM1I)                               \
  X(Uniform3f, UNIFORM3F)                               \
  X(UniformMatrix4fv, UNIFORMMATRIX4FV)                 \
  X(UseProgram, USEPROGRAM)                             \
  X(VertexAttrib3f, VERTEXATTRIB3F)                     \
  X(VertexAttribPointer, VERTEXATTRIBPOINTER)           \
  X(Viewport, VIEWPORT)

/// The function table: `gl.Clear(GL_COLOR_BUFFER_BIT)` etc. Every entry is non-null once a
/// context is created.
struct GlFunctions {
#define PLAVIS_GL_DECLARE(name, type) PFNGL##type##PROC name = nullptr;
  PLAVIS_GL_FUNCTIONS(PLAVIS_GL_DECLARE)
#undef PLAVIS_GL_DECLARE
};

/// Throws core::Error("<file>:<line>: <what>: GL error 0x...") if glGetError reports an error
/// (STYLE.md 5: one checking macro that records where). Use PLAVIS_GL_CHECK(gl, what).
void CheckGl(const GlFunctions& gl, std::string_view what, const char* file, int line);
#define PLAVIS_GL_CHECK(gl, what) ::plavis::stimuli::CheckGl((gl), (what), __FILE__, __LINE__)

/// An offscreen GL context with its framebuffer object (RGBA8 colour + 24-bit depth renderbuffers,
/// width × height), current on the creating thread. RAII: the destructor releases the FBO and the
/// context. One context is used by one thread; several contexts (of either backend) may coexist
/// and MakeCurrent switches between them.
class GlContext {
 public:
  /// Creates the context, its FBO and makes it current (viewport = the whole FBO). Throws
  /// core::Error naming every backend tried and why it failed (library missing, no display, no
  /// GL 3.3 core context ...), or InputError for a size outside 1 … 16384.
  static std::unique_ptr<GlContext> Create(int width, int height,
                                           GlBackend backend = GlBackend::kAuto);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  /// "osmesa" or "egl".
  std::string_view backend() const;
  /// The renderer string of the driver (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)").
  const std::string& renderer() const { return renderer_; }
  const GlFunctions& gl() const { return gl_; }
  int width() const { return width_; }
  int height() const { return height_; }

  /// Makes this context current on the calling thread and binds its FBO (a no-op when it already
  /// is). Call before drawing when several contexts exist.
  void MakeCurrent() const;
  /// MakeCurrent without throwing: false when the context cannot be made current on this
  /// thread (e.g. it is still current on another thread).
  bool TryMakeCurrent() const noexcept;
  /// The FBO's colour as an RGB image, (0, 0) at the top left (GL's origin is bottom-left: rows
  /// are flipped). Alpha is dropped.
  core::Image ReadPixels() const;

  struct Impl;

 private:
  GlContext() = default;
  std::unique_ptr<Impl> impl_;
  GlFunctions gl_;
  std::string renderer_;
  int width_ = 0, height_ = 0;
  unsigned fbo_ = 0, colour_rb_ = 0, depth_rb_ = 0;
};

}  // namespace plavis::stimuli
