#pragma once
// The four appearance models of the thesis (section 2.4) and their folders
// MODEL/appearance/<look>/<kind>/ (docs/FORMATS.md "Appearance models"):
//  - tex_lin: T = T0 + M_T α (eq. 2.2), the texture of the face in texture space;
//  - tex_cst: M_T = 0, T0 the texture of one reference image;
//  - la_lin:  LA = LA0 + M_LA α (eq. 2.9), the local descriptors (eq. 2.8) of l selected points;
//  - la_cst:  M_LA = 0, LA0 the descriptors of the reference image.
// Immutable once built; Predict() is allocation-free (the tracker calls it per evaluation).

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "tracker/appearance/gaussian_filters.h"
#include "tracker/appearance/texture_space.h"
#include "tracker/model/shape_model.h"

namespace plavis::tracker {

enum class AppearanceKind { kTexLin, kTexCst, kLaLin, kLaCst };
/// "tex_lin", "tex_cst", "la_lin", "la_cst".
const char* AppearanceKindName(AppearanceKind kind);
/// Throws InputError naming `what` for another name.
AppearanceKind ParseAppearanceKind(const std::string& name, const std::string& what);
inline bool IsTextureKind(AppearanceKind k) {
  return k == AppearanceKind::kTexLin || k == AppearanceKind::kTexCst;
}
inline bool IsLinearKind(AppearanceKind k) {
  return k == AppearanceKind::kTexLin || k == AppearanceKind::kLaLin;
}

/// tex_lin / tex_cst.
struct TextureModel {
  AppearanceKind kind = AppearanceKind::kTexLin;
  std::string look;
  std::vector<std::string> parameters;  ///< the shape model's, in order
  std::string reference_viseme;         ///< the image of tex_cst (recorded for tex_lin too)
  TextureSpace space;
  TextureSampling sampling = TextureSampling::kNearest;  ///< used to build it; use it to track
  /// Per texel: 1 when modelled (seen in enough training images; for tex_cst, in the
  /// reference image). The tracker leaves invalid texels out of its residual.
  std::vector<std::uint8_t> valid;
  /// T0, 3 per texel (R, G, B in 0 … 255), eq. 2.1's order.
  Eigen::VectorXf t0;
  /// M_T, 3 m × parameters (R, G, B per texel and σ of α); no columns for tex_cst.
  Eigen::MatrixXf mt;
  /// out[0 .. 3m) = T0 + M_T α (eq. 2.2). α has one value per parameter (ignored by tex_cst).
  void Predict(const Eigen::VectorXd& alpha, float* out) const;
};

/// la_lin / la_cst.
struct LocalAppearanceModel {
  AppearanceKind kind = AppearanceKind::kLaLin;
  std::string look;
  std::vector<std::string> parameters;
  std::string reference_viseme;
  LocalFilterOptions filter;  ///< σ0 (px of the training camera), e, rule, colour weights
  double px_per_mm = 0;       ///< the training camera's scale at the face (to rescale σ0)
  std::vector<int> points;    ///< the l selected model points (indices into the shape model)
  std::vector<std::string> point_names;
  /// LA0, 8 per point (eq. 2.8's order), point-major.
  Eigen::VectorXf la0;
  /// M_LA, 8 l × parameters; no columns for la_cst.
  Eigen::MatrixXf mla;
  /// out[0 .. 8l) = LA0 + M_LA α (eq. 2.9).
  void Predict(const Eigen::VectorXd& alpha, float* out) const;
};

/// Writes a model folder's files into `dir` (created; the caller makes the whole look folder
/// atomic): appearance.json, plus texels.tsv and texture.f32 (texture) or descriptors.tsv
/// (local appearance). Throws core::Error when a file cannot be written.
void SaveTextureModel(const TextureModel& model, const std::filesystem::path& dir);
void SaveLocalAppearanceModel(const LocalAppearanceModel& model, const std::filesystem::path& dir);

/// Reads a model folder written by the savers (exact round trip). Throws InputError naming
/// the file (and line, field) of anything inconsistent with the format or with `shape`
/// (parameter names, point indices and names).
TextureModel LoadTextureModel(const std::filesystem::path& dir, const ShapeModel& shape);
LocalAppearanceModel LoadLocalAppearanceModel(const std::filesystem::path& dir,
                                              const ShapeModel& shape);

/// MODEL/appearance/<look>/<kind>, checked to exist: throws InputError naming the folder and
/// the command that builds it when the model folder has no such look or kind.
std::filesystem::path AppearanceModelDir(const std::filesystem::path& model_dir,
                                         const std::string& look, AppearanceKind kind);

}  // namespace plavis::tracker
