#pragma once
// The GLSL 330 core sources of the renderers (renderer.cc), in their own unit so that the
// renderer's file holds its C++ alone. The Gouraud vertex and the textured fragment shaders are
// preceded by "#version 330 core" and kLightingGlsl (the lighting both share) when compiled.

namespace plavis::stimuli::shaders {

/// Depth pre-pass: positions alone.
extern const char* const kDepthVs;
extern const char* const kDepthFs;
/// Dots and beads: point sprites moved towards the camera.
extern const char* const kPointsVs;
extern const char* const kPointsFs;
/// Two-sided diffuse and specular lighting in the camera frame (FacingNormal, Diffuse, Specular).
extern const char* const kLightingGlsl;
/// Gouraud shading (lit per vertex).
extern const char* const kGouraudVs;
extern const char* const kGouraudFs;
/// Textured skin (lit per fragment).
extern const char* const kTexturedVs;
extern const char* const kTexturedFs;

}  // namespace plavis::stimuli::shaders
