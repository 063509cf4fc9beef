#include "stimuli/render/gl_program.h"

#include "core/error.h"

namespace plavis::stimuli {

std::array<float, 16> ColumnMajor(const Eigen::Matrix4d& m) {
  std::array<float, 16> out;
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) out[4 * c + r] = static_cast<float>(m(r, c));
  }
  return out;
}

GlProgram::GlProgram(const GlFunctions& gl, const std::string& vs, const std::string& fs,
                     std::string_view name)
    : gl_(gl) {
  const GLuint v = Compile(GL_VERTEX_SHADER, vs, name);
  const GLuint f = Compile(GL_FRAGMENT_SHADER, fs, name);
  id_ = gl.CreateProgram();
  gl.AttachShader(id_, v);
  gl.AttachShader(id_, f);
  gl.LinkProgram(id_);
  gl.DeleteShader(v);
  gl.DeleteShader(f);
  GLint ok = 0;
  gl.GetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {};
    gl.GetProgramInfoLog(id_, sizeof(log), nullptr, log);
    throw core::Error("linking the " + std::string(name) + " shaders: " + log);
  }
}

GLuint GlProgram::Compile(GLenum type, const std::string& source, std::string_view name) {
  const GLuint s = gl_.CreateShader(type);
  const char* text = source.c_str();
  gl_.ShaderSource(s, 1, &text, nullptr);
  gl_.CompileShader(s);
  GLint ok = 0;
  gl_.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {};
    gl_.GetShaderInfoLog(s, sizeof(log), nullptr, log);
    throw core::Error("compiling the " + std::string(name) + " shader: " + log);
  }
  return s;
}

}  // namespace plavis::stimuli
