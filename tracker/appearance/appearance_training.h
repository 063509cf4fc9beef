#pragma once
// The two halves of `plavis appearance build` (internal to tracker/appearance): the texture
// models (section 2.2) and the local appearance models (section 2.3), each with its part of
// the report and its figures.

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "tracker/appearance/appearance_builder.h"
#include "tracker/appearance/appearance_statistics.h"
#include "tracker/model/face_mesh.h"
#include "tracker/model/shape_model.h"

namespace plavis::tracker {

/// The training set's images (BGR, all visemes in order), all of the calibrated camera's
/// size. Throws InputError naming an unreadable image or one of another size.
std::vector<cv::Mat> ReadTrainingImages(const TrainingSet& set, bool quiet);

/// tex_lin and/or tex_cst (options.kinds), report["texture"], figures fig2.*-texture.
void TrainTextureModels(const TrainingSet& set, const std::vector<cv::Mat>& images,
                        const ShapeModel& shape, const FaceMesh& mesh,
                        const AppearanceBuildOptions& options, AppearanceBuild* out);

/// la_lin and/or la_cst, report["local"], figure fig2.11.
void TrainLocalModels(const TrainingSet& set, const std::vector<cv::Mat>& images,
                      const ShapeModel& shape, const FaceMesh& mesh,
                      const AppearanceBuildOptions& options, AppearanceBuild* out);

/// The α of the given visemes (rows × parameters), and the regression design [1 α].
Eigen::MatrixXd TrainingAlphas(const TrainingSet& set, const std::vector<int>& rows);
Eigen::MatrixXd RegressionDesign(const Eigen::MatrixXd& alpha);
/// The median of the finite values (NaN when none).
double FiniteMedian(std::vector<double> values);

/// Fig. 2.6 for one kind of data: per viseme, the RMS over its present responses (with
/// use[j]) of the data minus the training mean, minus the linear model's prediction and minus
/// the constant model's (n × q each); a box plot of train/test before/after as `figure.file`.
struct ResidualFigure {
  std::string lin, cst;  ///< kind names
  std::string title, y_label, file;
};
core::Json ResidualRmsReport(const TrainingSet& set, const Eigen::MatrixXf& y,
                             const PresenceMask& present, const Eigen::MatrixXf& lin,
                             const Eigen::MatrixXf& cst, const std::vector<std::uint8_t>& use,
                             const ResidualFigure& figure, AppearanceBuild* out);

/// The camera's scale at the face (px per mm): the mean image displacement of 1 mm moves
/// across the line of sight at the centroid of `world_points`.
double ScaleAtPoints(const Matrix34& P, const Eigen::Matrix3Xd& world_points);

}  // namespace plavis::tracker
