#pragma once
// A linked GLSL program of the renderers (renderer.cc) and its uniforms: RAII around the GL
// program object, compile and link errors thrown with GL's log.

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>

#include "stimuli/gl/gl_context.h"

namespace plavis::stimuli {

/// A 4 × 4 matrix in GL's column-major float order.
std::array<float, 16> ColumnMajor(const Eigen::Matrix4d& m);

/// A linked GLSL program; the destructor deletes it (the context must be current).
class GlProgram {
 public:
  /// Compiles `vs` and `fs` and links them; throws core::Error with GL's log, naming the
  /// program (`name`), when either fails.
  GlProgram(const GlFunctions& gl, const std::string& vs, const std::string& fs,
            std::string_view name);
  ~GlProgram() { gl_.DeleteProgram(id_); }
  GlProgram(const GlProgram&) = delete;
  GlProgram& operator=(const GlProgram&) = delete;
  void Use() const { gl_.UseProgram(id_); }
  GLint Uniform(const char* name) const { return gl_.GetUniformLocation(id_, name); }
  void SetMatrix(const char* name, const Eigen::Matrix4d& m) const {
    const auto values = ColumnMajor(m);
    gl_.UniformMatrix4fv(Uniform(name), 1, GL_FALSE, values.data());
  }
  void SetVector(const char* name, const Eigen::Vector3d& v) const {
    gl_.Uniform3f(Uniform(name), static_cast<float>(v.x()), static_cast<float>(v.y()),
                  static_cast<float>(v.z()));
  }
  void SetFloat(const char* name, double v) const {
    gl_.Uniform1f(Uniform(name), static_cast<float>(v));
  }
  void SetInt(const char* name, int v) const { gl_.Uniform1i(Uniform(name), v); }

 private:
  GLuint Compile(GLenum type, const std::string& source, std::string_view name);
  const GlFunctions& gl_;
  GLuint id_ = 0;
};

}  // namespace plavis::stimuli
