// The GLSL 330 core sources of the renderers (shaders.h).

#include "stimuli/render/shaders.h"

namespace plavis::stimuli::shaders {

const char* const kDepthVs = R"(#version 330 core
layout(location = 0) in vec3 position;
uniform mat4 clip_from_world;
void main() { gl_Position = clip_from_world * vec4(position, 1.0); }
)";
const char* const kDepthFs = R"(#version 330 core
out vec4 colour;
void main() { colour = vec4(0.0); }
)";
// Dots and beads: point sprites moved `offset_mm` towards the camera (same projection).
const char* const kPointsVs = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 colour_in;
layout(location = 2) in float size_px;
uniform mat4 clip_from_world;
uniform vec3 camera;
uniform float offset_mm;
out vec3 colour;
void main() {
  vec3 p = position + offset_mm * normalize(camera - position);
  gl_Position = clip_from_world * vec4(p, 1.0);
  gl_PointSize = size_px;
  colour = colour_in;
}
)";
const char* const kPointsFs = R"(#version 330 core
in vec3 colour;
uniform int round_dots;
out vec4 out_colour;
void main() {
  if (round_dots == 1 && length(gl_PointCoord - vec2(0.5)) > 0.5) discard;
  out_colour = vec4(colour, 1.0);
}
)";
// Lighting shared by the Gouraud (per vertex) and textured (per fragment) programs; directions
// in the camera frame, towards the lights. Two-sided: a normal facing away is flipped.
const char* const kLightingGlsl = R"(
uniform vec3 key_dir;
uniform vec3 fill_dir;
uniform float key, fill, ambient, specular, shininess;
vec3 FacingNormal(vec3 n, vec3 to_eye) {
  if (dot(n, n) < 1e-12) return to_eye;
  n = normalize(n);
  return dot(n, to_eye) < 0.0 ? -n : n;
}
float Diffuse(vec3 n) {
  return ambient + key * max(dot(n, key_dir), 0.0) + fill * max(dot(n, fill_dir), 0.0);
}
float Specular(vec3 n, vec3 to_eye) {
  vec3 h = normalize(key_dir + to_eye);
  return key * specular * pow(max(dot(n, h), 0.0), shininess);
}
)";
const char* const kGouraudVs = R"(
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
uniform mat4 clip_from_world;
uniform mat4 cam_from_world;
uniform float grey;
out vec3 colour;
void main() {
  vec3 p = (cam_from_world * vec4(position, 1.0)).xyz;
  vec3 to_eye = normalize(-p);
  vec3 n = FacingNormal(mat3(cam_from_world) * normal, to_eye);
  colour = vec3(grey * Diffuse(n));
  gl_Position = clip_from_world * vec4(position, 1.0);
}
)";
const char* const kGouraudFs = R"(#version 330 core
in vec3 colour;
out vec4 out_colour;
void main() { out_colour = vec4(colour, 1.0); }
)";
const char* const kTexturedVs = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 colour_in;
layout(location = 3) in vec2 uv_in;
uniform mat4 clip_from_world;
uniform mat4 cam_from_world;
out vec3 p_cam;
out vec3 n_cam;
out vec3 colour;
out vec2 uv;
void main() {
  p_cam = (cam_from_world * vec4(position, 1.0)).xyz;
  n_cam = mat3(cam_from_world) * normal;
  colour = colour_in;
  uv = uv_in;
  gl_Position = clip_from_world * vec4(position, 1.0);
}
)";
const char* const kTexturedFs = R"(
in vec3 p_cam;
in vec3 n_cam;
in vec3 colour;
in vec2 uv;
uniform sampler2D tex;
uniform int has_texture;
out vec4 out_colour;
void main() {
  vec3 to_eye = normalize(-p_cam);
  vec3 n = FacingNormal(n_cam, to_eye);
  vec3 albedo = colour * (has_texture == 1 ? texture(tex, uv).rgb : vec3(1.0));
  out_colour = vec4(albedo * Diffuse(n) + vec3(Specular(n, to_eye)), 1.0);
}
)";

}  // namespace plavis::stimuli::shaders
