// Offscreen GL through OSMesa or EGL surfaceless, both opened with dlopen (see gl_context.h).

#include "stimuli/gl/gl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <dlfcn.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace plavis::stimuli {
namespace {

// OSMesa's C API, declared here rather than through <GL/osmesa.h> (which pulls in the legacy
// <GL/gl.h> prototypes). Values from Mesa's osmesa.h.
using OSMesaContext = struct osmesa_context*;
using OsMesaCreateContextAttribsFn = OSMesaContext (*)(const int*, OSMesaContext);
using OsMesaMakeCurrentFn = GLboolean (*)(OSMesaContext, void*, GLenum, GLsizei, GLsizei);
using OsMesaDestroyContextFn = void (*)(OSMesaContext);
using OsMesaGetProcAddressFn = void (*(*)(const char*))();
constexpr int kOsMesaFormat = 0x22;
constexpr int kOsMesaDepthBits = 0x30;
constexpr int kOsMesaProfile = 0x33;
constexpr int kOsMesaCoreProfile = 0x34;
constexpr int kOsMesaMajor = 0x36;
constexpr int kOsMesaMinor = 0x37;

// A library opened once per process and never closed: Mesa registers exit-time handlers, so
// unloading it while the process runs is unsafe. Returns nullptr and sets `error` on failure.
void* OpenLibrary(const std::vector<const char*>& names, std::string* error) {
  static std::mutex mutex;
  std::lock_guard lock(mutex);
  std::string tried;
  for (const char* name : names) {
    if (void* handle = dlopen(name, RTLD_NOW | RTLD_LOCAL)) return handle;
    const char* why = dlerror();
    tried += std::string(tried.empty() ? "" : "; ") + (why ? why : name);
  }
  *error = tried;
  return nullptr;
}

template <typename Fn>
Fn Symbol(void* library, const char* name, std::string* missing) {
  void* p = dlsym(library, name);
  if (p == nullptr) *missing += std::string(missing->empty() ? "" : ", ") + name;
  return reinterpret_cast<Fn>(p);
}

// The process-wide current context of each thread, so that MakeCurrent is free when nothing
// changed and releases the other context (possibly of the other backend) when it did.
thread_local const GlContext* g_current = nullptr;
/// What kAuto means in this process (SetPreferredGlBackend).
std::atomic<GlBackend> g_preferred{GlBackend::kAuto};

}  // namespace

// One backend: its context, how to make it current / release it, how to fetch functions.
struct GlContext::Impl {
  virtual ~Impl() = default;
  virtual const char* name() const = 0;
  virtual bool MakeCurrent() = 0;
  virtual void Release() = 0;
  virtual void* GetProc(const char* name) = 0;
};

namespace {

class OsMesaImpl final : public GlContext::Impl {
 public:
  // Returns nullptr and sets `error` when OSMesa cannot give a GL 3.3 core context.
  static std::unique_ptr<OsMesaImpl> Create(std::string* error) {
    void* lib = OpenLibrary({"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}, error);
    if (lib == nullptr) return nullptr;
    auto impl = std::unique_ptr<OsMesaImpl>(new OsMesaImpl);
    std::string missing;
    impl->create_ =
        Symbol<OsMesaCreateContextAttribsFn>(lib, "OSMesaCreateContextAttribs", &missing);
    impl->make_current_ = Symbol<OsMesaMakeCurrentFn>(lib, "OSMesaMakeCurrent", &missing);
    impl->destroy_ = Symbol<OsMesaDestroyContextFn>(lib, "OSMesaDestroyContext", &missing);
    impl->get_proc_ = Symbol<OsMesaGetProcAddressFn>(lib, "OSMesaGetProcAddress", &missing);
    if (!missing.empty()) {
      *error = "libOSMesa lacks " + missing;
      return nullptr;
    }
    // The FBO carries colour and depth: the OSMesa buffer itself is a 1 × 1 placeholder.
    const int attributes[] = {kOsMesaFormat,
                              GL_RGBA,
                              kOsMesaDepthBits,
                              0,
                              kOsMesaProfile,
                              kOsMesaCoreProfile,
                              kOsMesaMajor,
                              3,
                              kOsMesaMinor,
                              3,
                              0};
    impl->context_ = impl->create_(attributes, nullptr);
    if (impl->context_ == nullptr) {
      *error = "OSMesaCreateContextAttribs (GL 3.3 core) failed";
      return nullptr;
    }
    if (!impl->MakeCurrent()) {
      *error = "OSMesaMakeCurrent failed";
      return nullptr;
    }
    return impl;
  }
  ~OsMesaImpl() override {
    if (context_ != nullptr) destroy_(context_);
  }
  const char* name() const override { return "osmesa"; }
  bool MakeCurrent() override {
    return make_current_(context_, buffer_, GL_UNSIGNED_BYTE, 1, 1) == GL_TRUE;
  }
  void Release() override { make_current_(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0); }
  void* GetProc(const char* name) override { return reinterpret_cast<void*>(get_proc_(name)); }

 private:
  OsMesaImpl() = default;
  OsMesaCreateContextAttribsFn create_ = nullptr;
  OsMesaMakeCurrentFn make_current_ = nullptr;
  OsMesaDestroyContextFn destroy_ = nullptr;
  OsMesaGetProcAddressFn get_proc_ = nullptr;
  OSMesaContext context_ = nullptr;
  std::uint8_t buffer_[4] = {};
};

// The EGL entry points and the surfaceless display, initialised once per process (EGL displays
// are shared by every context of the process, so it is never terminated).
struct EglLibrary {
  PFNEGLGETPROCADDRESSPROC get_proc = nullptr;
  PFNEGLGETPLATFORMDISPLAYPROC get_platform_display = nullptr;
  PFNEGLINITIALIZEPROC initialize = nullptr;
  PFNEGLBINDAPIPROC bind_api = nullptr;
  PFNEGLCHOOSECONFIGPROC choose_config = nullptr;
  PFNEGLCREATECONTEXTPROC create_context = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_context = nullptr;
  PFNEGLMAKECURRENTPROC make_current = nullptr;
  PFNEGLGETERRORPROC get_error = nullptr;
  PFNEGLQUERYSTRINGPROC query_string = nullptr;
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string error;  // why the library or display is unusable (empty when usable)
};

const EglLibrary& Egl() {
  static const EglLibrary egl = [] {
    EglLibrary e;
    void* lib = OpenLibrary({"libEGL.so.1", "libEGL.so"}, &e.error);
    if (lib == nullptr) return e;
    std::string missing;
    e.get_proc = Symbol<PFNEGLGETPROCADDRESSPROC>(lib, "eglGetProcAddress", &missing);
    e.get_platform_display =
        Symbol<PFNEGLGETPLATFORMDISPLAYPROC>(lib, "eglGetPlatformDisplay", &missing);
    e.initialize = Symbol<PFNEGLINITIALIZEPROC>(lib, "eglInitialize", &missing);
    e.bind_api = Symbol<PFNEGLBINDAPIPROC>(lib, "eglBindAPI", &missing);
    e.choose_config = Symbol<PFNEGLCHOOSECONFIGPROC>(lib, "eglChooseConfig", &missing);
    e.create_context = Symbol<PFNEGLCREATECONTEXTPROC>(lib, "eglCreateContext", &missing);
    e.destroy_context = Symbol<PFNEGLDESTROYCONTEXTPROC>(lib, "eglDestroyContext", &missing);
    e.make_current = Symbol<PFNEGLMAKECURRENTPROC>(lib, "eglMakeCurrent", &missing);
    e.get_error = Symbol<PFNEGLGETERRORPROC>(lib, "eglGetError", &missing);
    e.query_string = Symbol<PFNEGLQUERYSTRINGPROC>(lib, "eglQueryString", &missing);
    if (!missing.empty()) {
      e.error = "libEGL lacks " + missing;
      return e;
    }
    const char* client = e.query_string(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (client == nullptr || std::strstr(client, "EGL_MESA_platform_surfaceless") == nullptr) {
      e.error = "EGL has no EGL_MESA_platform_surfaceless";
      return e;
    }
    e.display = e.get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (e.display == EGL_NO_DISPLAY || e.initialize(e.display, &major, &minor) != EGL_TRUE) {
      std::ostringstream s;
      s << "eglInitialize on the surfaceless platform failed (EGL error 0x" << std::hex
        << e.get_error() << ")";
      e.error = s.str();
      e.display = EGL_NO_DISPLAY;
    }
    return e;
  }();
  return egl;
}

class EglImpl final : public GlContext::Impl {
 public:
  static std::unique_ptr<EglImpl> Create(std::string* error) {
    const EglLibrary& egl = Egl();
    if (!egl.error.empty()) {
      *error = egl.error;
      return nullptr;
    }
    if (egl.bind_api(EGL_OPENGL_API) != EGL_TRUE) {
      *error = "eglBindAPI(EGL_OPENGL_API) failed";
      return nullptr;
    }
    // The surfaceless platform offers pbuffer configs only (eglChooseConfig's default surface
    // type is EGL_WINDOW_BIT); no surface is ever created from it.
    const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                        EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (egl.choose_config(egl.display, config_attributes, &config, 1, &count) != EGL_TRUE ||
        count < 1) {
      *error = "eglChooseConfig found no OpenGL config";
      return nullptr;
    }
    const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                         3,
                                         EGL_CONTEXT_MINOR_VERSION,
                                         3,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                         EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_NONE};
    auto impl = std::unique_ptr<EglImpl>(new EglImpl);
    impl->context_ = egl.create_context(egl.display, config, EGL_NO_CONTEXT, context_attributes);
    if (impl->context_ == EGL_NO_CONTEXT) {
      std::ostringstream s;
      s << "eglCreateContext (GL 3.3 core) failed (EGL error 0x" << std::hex << egl.get_error()
        << ")";
      *error = s.str();
      return nullptr;
    }
    if (!impl->MakeCurrent()) {
      *error = "eglMakeCurrent with no surface failed (EGL_KHR_surfaceless_context)";
      return nullptr;
    }
    return impl;
  }
  ~EglImpl() override {
    if (context_ != EGL_NO_CONTEXT) Egl().destroy_context(Egl().display, context_);
  }
  const char* name() const override { return "egl"; }
  bool MakeCurrent() override {
    return Egl().make_current(Egl().display, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) == EGL_TRUE;
  }
  void Release() override {
    Egl().make_current(Egl().display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  }
  void* GetProc(const char* name) override { return reinterpret_cast<void*>(Egl().get_proc(name)); }

 private:
  EglImpl() = default;
  EGLContext context_ = EGL_NO_CONTEXT;
};

std::unique_ptr<GlContext::Impl> CreateImpl(GlBackend backend, std::string* error) {
  if (backend == GlBackend::kOsMesa) return OsMesaImpl::Create(error);
  return EglImpl::Create(error);
}

}  // namespace

void CheckGl(const GlFunctions& gl, std::string_view what, const char* file, int line) {
  const GLenum code = gl.GetError();
  if (code != GL_NO_ERROR) {
    std::ostringstream s;
    s << file << ":" << line << ": " << what << ": GL error 0x" << std::hex << code;
    throw core::Error(s.str());
  }
}

GlBackend ParseGlBackend(std::string_view choice, std::string_view what) {
  if (choice == "osmesa") return GlBackend::kOsMesa;
  if (choice == "egl") return GlBackend::kEgl;
  if (choice.empty()) return GlBackend::kAuto;
  throw core::InputError(std::string(what) + "='" + std::string(choice) +
                         "': expected 'osmesa' or 'egl' (or unset: EGL, then OSMesa)");
}

void SetPreferredGlBackend(GlBackend backend) { g_preferred.store(backend); }

std::unique_ptr<GlContext> GlContext::Create(int width, int height, GlBackend backend) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384) {
    throw core::InputError("GL context size " + std::to_string(width) + "x" +
                           std::to_string(height) + ": expected 1 to 16384 pixels per side");
  }
  if (backend == GlBackend::kAuto) backend = g_preferred.load();
  const std::vector<GlBackend> order =
      backend == GlBackend::kAuto ? std::vector<GlBackend>{GlBackend::kEgl, GlBackend::kOsMesa}
                                  : std::vector<GlBackend>{backend};
  std::string failures;
  for (GlBackend b : order) {
    if (g_current != nullptr) {
      g_current->impl_->Release();
      g_current = nullptr;
    }
    std::string error;
    std::unique_ptr<Impl> impl = CreateImpl(b, &error);
    if (impl == nullptr) {
      failures += std::string(failures.empty() ? "" : "; ") +
                  (b == GlBackend::kOsMesa ? "OSMesa: " : "EGL surfaceless: ") + error;
      continue;
    }
    auto context = std::unique_ptr<GlContext>(new GlContext);
    context->impl_ = std::move(impl);
    context->width_ = width;
    context->height_ = height;
    std::string missing;
#define PLAVIS_GL_LOAD(name, type)                                                              \
  context->gl_.name = reinterpret_cast<PFNGL##type##PROC>(context->impl_->GetProc("gl" #name)); \
  if (context->gl_.name == nullptr) missing += " gl" #name;
    PLAVIS_GL_FUNCTIONS(PLAVIS_GL_LOAD)
#undef PLAVIS_GL_LOAD
    if (!missing.empty()) {
      failures += std::string(failures.empty() ? "" : "; ") + context->impl_->name() +
                  ": missing GL functions" + missing;
      context->impl_->Release();
      continue;
    }
    g_current = context.get();
    const GlFunctions& gl = context->gl_;
    const auto* renderer = reinterpret_cast<const char*>(gl.GetString(GL_RENDERER));
    context->renderer_ = renderer ? renderer : "";
    gl.GenFramebuffers(1, &context->fbo_);
    gl.BindFramebuffer(GL_FRAMEBUFFER, context->fbo_);
    gl.GenRenderbuffers(1, &context->colour_rb_);
    gl.BindRenderbuffer(GL_RENDERBUFFER, context->colour_rb_);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER,
                               context->colour_rb_);
    gl.GenRenderbuffers(1, &context->depth_rb_);
    gl.BindRenderbuffer(GL_RENDERBUFFER, context->depth_rb_);
    gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
    gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER,
                               context->depth_rb_);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      throw core::Error(std::string(context->backend()) +
                        ": framebuffer object RGBA8 + depth24 is incomplete");
    }
    gl.Viewport(0, 0, width, height);
    PLAVIS_GL_CHECK(gl, std::string(context->backend()) + ": creating the framebuffer object");
    return context;
  }
  throw core::Error("no offscreen OpenGL 3.3 core context could be created (tried " + failures +
                    "); install Mesa's libegl1 / libosmesa6, or set PLAVIS_GL=osmesa|egl");
}

GlContext::~GlContext() {
  if (impl_ == nullptr) return;
  // Never throws: a context destroyed on another thread than the one it was last current on
  // may not become current here (EGL_BAD_ACCESS); its GL objects then go with the context.
  bool current = g_current == this;
  if (!current && fbo_ != 0) {
    if (g_current != nullptr) g_current->impl_->Release();
    g_current = nullptr;
    current = impl_->MakeCurrent();
    if (current) g_current = this;
  }
  if (current && fbo_ != 0) {  // a context abandoned before its FBO existed may lack GL functions
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl_.DeleteRenderbuffers(1, &colour_rb_);
    gl_.DeleteRenderbuffers(1, &depth_rb_);
    gl_.DeleteFramebuffers(1, &fbo_);
  }
  if (current) impl_->Release();
  if (g_current == this) g_current = nullptr;
}

std::string_view GlContext::backend() const { return impl_->name(); }

void GlContext::MakeCurrent() const {
  if (g_current == this) return;
  if (g_current != nullptr) g_current->impl_->Release();
  g_current = nullptr;
  if (!impl_->MakeCurrent()) throw core::Error(std::string(backend()) + ": MakeCurrent failed");
  g_current = this;
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl_.Viewport(0, 0, width_, height_);
}

bool GlContext::TryMakeCurrent() const noexcept {
  if (g_current == this) return true;
  if (g_current != nullptr) g_current->impl_->Release();
  g_current = nullptr;
  if (!impl_->MakeCurrent()) return false;
  g_current = this;
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl_.Viewport(0, 0, width_, height_);
  return true;
}

core::Image GlContext::ReadPixels() const {
  MakeCurrent();
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width_) * height_ * 4);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl_.ReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  PLAVIS_GL_CHECK(gl_, std::string(backend()) + ": glReadPixels");
  core::Image image(width_, height_);
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* row = rgba.data() + static_cast<std::size_t>(height_ - 1 - y) * width_ * 4;
    for (int x = 0; x < width_; ++x) {
      image.at(x, y) = {row[4 * x], row[4 * x + 1], row[4 * x + 2]};
    }
  }
  return image;
}

}  // namespace plavis::stimuli
