#pragma once
// `plavis appearance build`: the appearance models of one look (thesis chapter 2) from a
// recording session and the speaker's shape model, with the chapter's diagnostics, written to
// MODEL/appearance/<look>/ (docs/FORMATS.md "Appearance models", docs/APPEARANCE.md).

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/image.h"
#include "core/json.h"
#include "tracker/appearance/appearance_model.h"
#include "tracker/appearance/gaussian_filters.h"
#include "tracker/appearance/robust_regression.h"
#include "tracker/appearance/texture_space.h"
#include "tracker/appearance/training_set.h"

namespace plavis::tracker {

struct AppearanceBuildOptions {
  std::string look = "beads";  ///< beads | teleconference
  std::vector<AppearanceKind> kinds = {AppearanceKind::kTexLin, AppearanceKind::kTexCst,
                                       AppearanceKind::kLaLin, AppearanceKind::kLaCst};
  /// How training images are read into texture space (the thesis: nearest).
  TextureSampling texture_sampling = TextureSampling::kNearest;
  TrainingSetOptions training;
  TextureSpaceOptions texture;
  RobustRegressionOptions regression;
  /// A texel (a point's descriptor) is modelled when seen in at least this share of the
  /// training images; a point must also be seen in the reference image to be selected.
  double min_present_fraction = 0.5;
  /// Section 2.3.2.1: the best points of each parameter kept in the local appearance model.
  int points_per_parameter = 20;
  /// Not in the thesis: up to this many rigid points added to the local appearance models'
  /// selection, points that no parameter moves by more than `rigid_max_mm` at ±3σ (forehead,
  /// brows, eye corners, nose), those of highest contrast first. The thesis's points are all
  /// moved by the articulation, which leaves the head pose loosely determined; these pin it
  /// (docs/APPEARANCE.md, "Rigid points"). 0: the thesis's selection.
  int rigid_points = 20;
  double rigid_max_mm = 0.5;
  /// σ0 of the descriptors (px); 0: LocalAppearanceSigma() of the calibrated camera's scale.
  double sigma_px = 0;
  double truncation_error = 1e-5;  ///< e of footnote 27
  TruncationRule truncation = TruncationRule::kThesis;
  ColourWeights colour;
  int eigen_visemes = 10;  ///< components reported (table 2.1)
  bool quiet = false;
  /// Throws core::InputError naming the option at fault and what is expected.
  void Check() const;
};

/// Everything a build produces, before it is written.
struct AppearanceBuild {
  TrainingSet training;
  std::optional<TextureModel> tex_lin, tex_cst;
  std::optional<LocalAppearanceModel> la_lin, la_cst;
  core::Json report;  ///< appearance-report.json
  /// Figures for the report: file name (under figures/) → PNG image or SVG text.
  std::vector<std::pair<std::string, core::Image>> png;
  std::vector<std::pair<std::string, std::string>> svg;
};

/// Builds the kinds of one look. Reads SESSION (never its truth/) and MODEL (the shape model
/// and its mesh.tsv). Progress on stderr unless options.quiet. Throws InputError naming the
/// file or option at fault.
AppearanceBuild BuildAppearance(const std::filesystem::path& session,
                                const std::filesystem::path& model_dir,
                                const AppearanceBuildOptions& options = {});

/// Writes MODEL/appearance/<look>/ atomically: training.tsv, camera.tsv, one folder per built
/// kind (kinds of that look built before and not rebuilt now are kept), appearance-report.json
/// and .html, figures/. Throws core::Error when it cannot be written.
void WriteAppearanceFolder(const AppearanceBuild& build, const std::filesystem::path& model_dir);

/// BuildAppearance, then WriteAppearanceFolder: what `plavis appearance build` runs. Returns
/// the report (appearance-report.json).
core::Json BuildAppearanceModels(const std::filesystem::path& session,
                                 const std::filesystem::path& model_dir,
                                 const AppearanceBuildOptions& options = {});

/// The report page (figures referenced under figures/).
std::string RenderAppearanceReport(const AppearanceBuild& build);

}  // namespace plavis::tracker
