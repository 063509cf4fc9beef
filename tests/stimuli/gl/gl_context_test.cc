// Tests of the offscreen GL context (stimuli/gl): both backends, exact clear colours, the
// top-left origin of ReadPixels and the error for a bad size. Expected pixels are worked out by
// hand from the GL rasterisation rules (a pixel is covered when its centre is inside).

#include "stimuli/gl/gl_context.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <string>

#include "core/error.h"

namespace plavis::stimuli {
namespace {

// Creates a context of the backend; nullptr (the test then skips) only when the backend's
// library is not installed. Any other failure is a test failure.
std::unique_ptr<GlContext> ContextOrSkip(GlBackend backend, int w, int h, std::string* why) {
  try {
    return GlContext::Create(w, h, backend);
  } catch (const core::Error& e) {
    *why = e.what();
    if (why->find("cannot open shared object") == std::string::npos) {
      ADD_FAILURE() << "backend present but unusable: " << *why;
    }
    return nullptr;
  }
}

class GlBackends : public ::testing::TestWithParam<GlBackend> {};

TEST_P(GlBackends, ClearColourIsReadBackExactly) {
  std::string why;
  auto context = ContextOrSkip(GetParam(), 7, 5, &why);
  if (!context) GTEST_SKIP() << "backend unavailable: " << why;
  const GlFunctions& gl = context->gl();
  // 51/255 = 0.2, 102/255 = 0.4, 204/255 = 0.8: exactly representable after rounding.
  gl.ClearColor(51 / 255.0f, 102 / 255.0f, 204 / 255.0f, 1);
  gl.Clear(GL_COLOR_BUFFER_BIT);
  const core::Image image = context->ReadPixels();
  ASSERT_EQ(image.width, 7);
  ASSERT_EQ(image.height, 5);
  for (const core::Rgb& p : image.pixels) {
    EXPECT_EQ(p.r, 51);
    EXPECT_EQ(p.g, 102);
    EXPECT_EQ(p.b, 204);
  }
  EXPECT_EQ(context->backend(), GetParam() == GlBackend::kOsMesa ? "osmesa" : "egl");
}

// A triangle with NDC corners (-1, 1), (0, 1), (-1, 0) covers, in an 8 × 8 image with (0, 0) at
// the top left, the pixels whose centres (x + 0.5, y + 0.5) satisfy x + y + 1 < 4 in window
// units of the top-left quadrant: x + y <= 2 (strict inside; centres on the hypotenuse x + y + 1
// = 4 do not exist). That is 6 pixels, all in the top-left quadrant.
TEST_P(GlBackends, TriangleInTopLeftNdcLandsTopLeft) {
  std::string why;
  auto context = ContextOrSkip(GetParam(), 8, 8, &why);
  if (!context) GTEST_SKIP() << "backend unavailable: " << why;
  const GlFunctions& gl = context->gl();
  const char* vs =
      "#version 330 core\nlayout(location = 0) in vec2 p;\n"
      "void main() { gl_Position = vec4(p, 0.0, 1.0); }\n";
  const char* fs =
      "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0, 0.0, 0.0, 1.0); }\n";
  GLuint v = gl.CreateShader(GL_VERTEX_SHADER);
  gl.ShaderSource(v, 1, &vs, nullptr);
  gl.CompileShader(v);
  GLuint f = gl.CreateShader(GL_FRAGMENT_SHADER);
  gl.ShaderSource(f, 1, &fs, nullptr);
  gl.CompileShader(f);
  GLuint program = gl.CreateProgram();
  gl.AttachShader(program, v);
  gl.AttachShader(program, f);
  gl.LinkProgram(program);
  GLint linked = 0;
  gl.GetProgramiv(program, GL_LINK_STATUS, &linked);
  ASSERT_EQ(linked, GL_TRUE);
  const float corners[] = {-1, 1, 0, 1, -1, 0};
  GLuint vao = 0, vbo = 0;
  gl.GenVertexArrays(1, &vao);
  gl.BindVertexArray(vao);
  gl.GenBuffers(1, &vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
  gl.BufferData(GL_ARRAY_BUFFER, sizeof(corners), corners, GL_STATIC_DRAW);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  gl.ClearColor(0, 0, 0, 1);
  gl.Clear(GL_COLOR_BUFFER_BIT);
  gl.UseProgram(program);
  gl.DrawArrays(GL_TRIANGLES, 0, 3);
  PLAVIS_GL_CHECK(gl, "draw");
  const core::Image image = context->ReadPixels();
  int red = 0;
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) {
      const bool expected = x + y <= 2;
      EXPECT_EQ(image.at(x, y).r == 255, expected) << "pixel " << x << "," << y;
      red += image.at(x, y).r == 255;
    }
  }
  EXPECT_EQ(red, 6);
  gl.DeleteBuffers(1, &vbo);
  gl.DeleteVertexArrays(1, &vao);
  gl.DeleteProgram(program);
  gl.DeleteShader(v);
  gl.DeleteShader(f);
}

INSTANTIATE_TEST_SUITE_P(Both, GlBackends, ::testing::Values(GlBackend::kOsMesa, GlBackend::kEgl),
                         [](const auto& info) {
                           return std::string(info.param == GlBackend::kOsMesa ? "OsMesa" : "Egl");
                         });

TEST(GlContext, TwoBackendsCoexistAndKeepTheirOwnPixels) {
  std::string why;
  auto a = ContextOrSkip(GlBackend::kOsMesa, 4, 4, &why);
  auto b = ContextOrSkip(GlBackend::kEgl, 4, 4, &why);
  if (!a || !b) GTEST_SKIP() << "a backend is unavailable: " << why;
  a->MakeCurrent();
  a->gl().ClearColor(1, 0, 0, 1);
  a->gl().Clear(GL_COLOR_BUFFER_BIT);
  b->MakeCurrent();
  b->gl().ClearColor(0, 0, 1, 1);
  b->gl().Clear(GL_COLOR_BUFFER_BIT);
  EXPECT_EQ(a->ReadPixels().at(2, 2).r, 255);
  EXPECT_EQ(a->ReadPixels().at(2, 2).b, 0);
  EXPECT_EQ(b->ReadPixels().at(2, 2).r, 0);
  EXPECT_EQ(b->ReadPixels().at(2, 2).b, 255);
}

TEST(GlContext, ThePreferredBackendIsWhatAutoMeans) {
  std::string why;
  if (!ContextOrSkip(GlBackend::kOsMesa, 2, 2, &why)) GTEST_SKIP() << why;
  SetPreferredGlBackend(GlBackend::kOsMesa);
  EXPECT_EQ(GlContext::Create(2, 2)->backend(), "osmesa");
  SetPreferredGlBackend(GlBackend::kAuto);
}

TEST(GlContext, ParsesTheBackendChoiceNamingWhereItCameFrom) {
  EXPECT_EQ(ParseGlBackend("osmesa", "x"), GlBackend::kOsMesa);
  EXPECT_EQ(ParseGlBackend("egl", "x"), GlBackend::kEgl);
  EXPECT_EQ(ParseGlBackend("", "x"), GlBackend::kAuto);
  try {
    ParseGlBackend("vulkan", "environment variable PLAVIS_GL");
    ADD_FAILURE() << "vulkan accepted";
  } catch (const core::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "environment variable PLAVIS_GL='vulkan': expected 'osmesa' or 'egl' (or unset: "
                 "EGL, then OSMesa)");
  }
}

TEST(GlContext, GlErrorsThrowWithTheirCodeAndPlace) {
  std::string why;
  auto context = ContextOrSkip(GlBackend::kAuto, 2, 2, &why);
  if (!context) GTEST_SKIP() << why;
  context->gl().Enable(0xFFFF);  // not a capability: GL_INVALID_ENUM = 0x500
  try {
    PLAVIS_GL_CHECK(context->gl(), "enabling nonsense");
    ADD_FAILURE() << "no error reported";
  } catch (const core::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("gl_context_test.cc:"), std::string::npos) << what;
    EXPECT_NE(what.find("enabling nonsense: GL error 0x500"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(PLAVIS_GL_CHECK(context->gl(), "after the error was read"));
}

TEST(GlContext, BadSizeIsAnInputError) {
  EXPECT_THROW(GlContext::Create(0, 10, GlBackend::kOsMesa), core::InputError);
}

}  // namespace
}  // namespace plavis::stimuli
