#include "tracker/appearance/appearance_builder.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/text.h"
#include "tracker/appearance/appearance_training.h"
#include "tracker/model/face_mesh.h"

namespace plavis::tracker {
namespace fs = std::filesystem;
using core::Json;

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

Json TrainingJson(const TrainingSet& set) {
  Json train = Json::array(), test = Json::array();
  std::vector<double> rms;
  int missing = 0;
  for (const TrainingViseme& v : set.visemes) {
    (v.test ? test : train).push_back(v.name);
    rms.push_back(v.inversion.rms_mm);
    missing = std::max(missing, v.missing_points);
  }
  Json studio = Json::array();
  for (const CalibrationResult& c : set.studio_calibration) studio.push_back(c.rms_px);
  return {{"visemes", set.visemes.size()},
          {"reference_viseme", set.visemes[set.reference].name},
          {"train", train},
          {"test", test},
          {"split_rule",
           "every 5th viseme of visemes.tsv from the 3rd (positions 2, 7, 12, ...), the next "
           "one when it is the reference, until 20 % are held out"},
          {"inversion_rms_mm",
           {{"median", FiniteMedian(rms)}, {"max", *std::max_element(rms.begin(), rms.end())}}},
          {"max_missing_points", missing},
          {"studio_calibration_rms_px", studio}};
}

}  // namespace

void AppearanceBuildOptions::Check() const {
  CheckLookName(look, "--look");
  if (kinds.empty())
    throw core::InputError("--kinds: expected at least one of tex_lin, tex_cst, la_lin, la_cst");
  training.Check();
  texture.Check();
  regression.Check();
  colour.Check();
  if (!(min_present_fraction > 0 && min_present_fraction <= 1)) {
    throw core::InputError(core::Format("appearance: min_present_fraction = %g, expected in (0, 1]",
                                        min_present_fraction));
  }
  if (rigid_points < 0)
    throw core::InputError(
        core::Format("appearance: rigid_points = %d, expected >= 0", rigid_points));
  if (!(rigid_max_mm >= 0 && std::isfinite(rigid_max_mm)))
    throw core::InputError(
        core::Format("appearance: rigid_max_mm = %g, expected a finite value >= 0", rigid_max_mm));
  if (points_per_parameter < 1)
    throw core::InputError(
        core::Format("appearance: points_per_parameter = %d, expected >= 1", points_per_parameter));
  if (!(sigma_px >= 0) || !std::isfinite(sigma_px))
    throw core::InputError(
        core::Format("--sigma: %g px, expected >= 0 (0: from the camera's scale)", sigma_px));
  if (!(truncation_error > 0 && truncation_error < 1))
    throw core::InputError(
        core::Format("appearance: truncation_error = %g, expected in (0, 1)", truncation_error));
  if (eigen_visemes < 0 || eigen_visemes > 100)
    throw core::InputError(
        core::Format("appearance: eigen_visemes = %d, expected in [0, 100]", eigen_visemes));
}

std::vector<cv::Mat> ReadTrainingImages(const TrainingSet& set, bool quiet) {
  std::vector<cv::Mat> images;
  core::Progress progress("reading training images", static_cast<std::int64_t>(set.visemes.size()),
                          quiet);
  for (const TrainingViseme& v : set.visemes) {
    cv::Mat image = cv::imread(v.image.string(), cv::IMREAD_COLOR);
    if (image.empty()) throw core::InputError(v.image.string() + ": not a readable image");
    if (image.cols != set.camera.width || image.rows != set.camera.height) {
      throw core::InputError(core::Format("%s: %d × %d px, expected %d × %d like the other images",
                                          v.image.string().c_str(), image.cols, image.rows,
                                          set.camera.width, set.camera.height));
    }
    images.push_back(std::move(image));
    progress.Update(static_cast<std::int64_t>(images.size()));
  }
  progress.Finish();
  return images;
}

AppearanceBuild BuildAppearance(const fs::path& session, const fs::path& model_dir,
                                const AppearanceBuildOptions& options) {
  options.Check();
  const auto start = Clock::now();
  Json seconds = Json::object();
  const ShapeModel shape = LoadShapeModel(model_dir);
  const FaceMesh mesh = LoadFaceMesh(model_dir, shape);
  TrainingSetOptions training = options.training;
  training.quiet = options.quiet;

  AppearanceBuild build;
  auto phase = Clock::now();
  build.training = BuildTrainingSet(session, shape, options.look, training);
  seconds["training_set"] = Since(phase);
  phase = Clock::now();
  const std::vector<cv::Mat> images = ReadTrainingImages(build.training, options.quiet);
  seconds["read_images"] = Since(phase);
  phase = Clock::now();
  TrainTextureModels(build.training, images, shape, mesh, options, &build);
  seconds["texture"] = Since(phase);
  phase = Clock::now();
  TrainLocalModels(build.training, images, shape, mesh, options, &build);
  seconds["local"] = Since(phase);
  seconds["total"] = Since(start);

  Json& r = build.report;
  r["format"] = "plavis-appearance-report-1";
  r["session"] = session.string();
  r["model"] = model_dir.string();
  r["look"] = options.look;
  Json kinds = Json::array();
  for (const AppearanceKind k : options.kinds) kinds.push_back(AppearanceKindName(k));
  r["kinds"] = kinds;
  r["camera"] = {{"width", build.training.camera.width},
                 {"height", build.training.camera.height},
                 {"calibration_rms_px", build.training.calibration.rms_px}};
  r["training"] = TrainingJson(build.training);
  r["seconds"] = seconds;
  return build;
}

void WriteAppearanceFolder(const AppearanceBuild& build, const fs::path& model_dir) {
  const std::string& look = build.training.look;
  const fs::path dir = model_dir / "appearance" / look;
  fs::create_directories(model_dir / "appearance");
  core::AtomicDirectory out(dir);
  const fs::path& stage = out.staging();
  // Kinds of this look built before and not rebuilt now are carried over.
  for (const AppearanceKind k : {AppearanceKind::kTexLin, AppearanceKind::kTexCst,
                                 AppearanceKind::kLaLin, AppearanceKind::kLaCst}) {
    const bool rebuilt = (k == AppearanceKind::kTexLin && build.tex_lin) ||
                         (k == AppearanceKind::kTexCst && build.tex_cst) ||
                         (k == AppearanceKind::kLaLin && build.la_lin) ||
                         (k == AppearanceKind::kLaCst && build.la_cst);
    const fs::path old = dir / AppearanceKindName(k);
    if (!rebuilt && fs::is_directory(old))
      fs::copy(old, stage / AppearanceKindName(k), fs::copy_options::recursive);
  }
  const ShapeModel shape = LoadShapeModel(model_dir);
  core::WriteFileAtomically(stage / "training.tsv", TrainingTsv(build.training, shape));
  core::WriteFileAtomically(stage / "camera.tsv", CameraTsv(build.training));
  if (build.tex_lin) SaveTextureModel(*build.tex_lin, stage / "tex_lin");
  if (build.tex_cst) SaveTextureModel(*build.tex_cst, stage / "tex_cst");
  if (build.la_lin) SaveLocalAppearanceModel(*build.la_lin, stage / "la_lin");
  if (build.la_cst) SaveLocalAppearanceModel(*build.la_cst, stage / "la_cst");
  fs::create_directories(stage / "figures");
  for (const auto& [name, image] : build.png) core::WritePng(stage / "figures" / name, image);
  for (const auto& [name, svg] : build.svg)
    core::WriteFileAtomically(stage / "figures" / name, svg + "\n");
  core::WriteFileAtomically(stage / "appearance-report.json", build.report.dump(2) + "\n");
  core::WriteFileAtomically(stage / "appearance-report.html", RenderAppearanceReport(build));
  out.Commit();
}

Json BuildAppearanceModels(const fs::path& session, const fs::path& model_dir,
                           const AppearanceBuildOptions& options) {
  if (!fs::is_regular_file(model_dir / "model.json")) {
    throw core::InputError(
        "--model " + model_dir.string() +
        ": not a model folder (no model.json; build one with plavis model build)");
  }
  core::PrepareOutputParent(model_dir / "appearance" / options.look);
  AppearanceBuild build = BuildAppearance(session, model_dir, options);
  WriteAppearanceFolder(build, model_dir);
  return std::move(build.report);
}

}  // namespace plavis::tracker
