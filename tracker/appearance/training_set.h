#pragma once
// The training material of the appearance models (thesis sections 2.2-2.3 and 4.2.1), as a
// lab obtains it: the tracking camera of a look calibrated by DLT on its images of the
// calibration object (SESSION/tracking/<look>/calibration/), each viseme's 3D points
// triangulated from the session's four views and the shape model inverted on them to get the
// (α, t, r) of each training image, and 20 % of the visemes held out as test material. Never
// reads SESSION/truth/.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "tracker/build/calibration.h"
#include "tracker/build/model_builder.h"
#include "tracker/fit/inversion.h"
#include "tracker/model/camera.h"
#include "tracker/model/shape_model.h"

namespace plavis::tracker {

/// The two looks of the thesis's corpora (section 2.2.1.2): "beads" and "teleconference".
/// Throws InputError naming `what` for another name.
void CheckLookName(const std::string& look, const std::string& what);

/// The calibration object's beads and their labels in one camera's image:
/// DIR/object.tsv (`bead x y z`) and DIR/labels.tsv (`bead u v`) (docs/FORMATS.md). Throws
/// InputError naming the file and line of anything missing or inconsistent.
std::vector<Correspondence> ReadCalibrationFolder(const std::filesystem::path& dir);

struct TrainingSetOptions {
  CalibrationOptions calibration;  ///< of the tracking camera and of the four studio views
  InversionOptions inversion;      ///< of the shape model on each viseme's 3D points
  /// Share of the visemes held out of the appearance models' training (section 4.2.1).
  double test_fraction = 0.2;
  /// The held-out visemes: every `test_stride`-th viseme of visemes.tsv from position
  /// `test_offset` (0-based), the reference viseme skipped (docs/APPEARANCE.md says why).
  int test_stride = 5;
  int test_offset = 2;
  /// The reference image of tex_cst and la_cst (section 2.4); empty: "rest" when filmed, else
  /// the viseme whose inverted α is closest to the neutral posture (smallest ||α||).
  std::string reference_viseme;
  bool quiet = false;
  /// Throws core::InputError naming the option at fault and what is expected.
  void Check() const;
};

/// One viseme of the training set.
struct TrainingViseme {
  std::string name;
  std::filesystem::path image;  ///< absolute path of its image in the look's folder
  bool test = false;            ///< held out (section 4.2.1)
  Inversion inversion;          ///< α (σ), pose world_from_skull, rms_mm
  int missing_points = 0;       ///< model points not triangulated (seen in < 2 views)
};

struct TrainingSet {
  std::string look;
  Camera camera;  ///< the calibrated tracking camera, named tracking_<look> as in the truth
  CalibrationResult calibration;                      ///< of that camera
  std::vector<CalibrationResult> studio_calibration;  ///< of the session's four views
  std::vector<TrainingViseme> visemes;                ///< in visemes.tsv's order
  int reference = -1;            ///< index of the reference viseme in `visemes` (never held out)
  std::vector<int> train, test;  ///< indices into `visemes`
};

/// The held-out visemes of n (section 4.2.1): positions test_offset, test_offset + test_stride,
/// … of visemes.tsv (the next position when one is the reference), then the next passes
/// (test_offset + 1, …) while fewer than round(test_fraction × n) are held out; the reference
/// and at least one other viseme are always trained on. The thesis does not say which 20 % it
/// held out; visemes.tsv lists the vowels, then each consonant in its contexts, so a stride of
/// 5 (coprime with the 3 contexts) draws evenly from every class.
std::vector<bool> HeldOutVisemes(int n, int reference, const TrainingSetOptions& options);

/// Reads SESSION/ and SESSION/tracking/<look>/ and builds the training set of that look.
/// Shows progress on stderr unless options.quiet. Throws InputError naming the file, line or
/// option at fault: a missing folder or file, a tracking viseme list that is not the
/// session's (same visemes, same order), an unreadable image or images of different sizes,
/// fewer than 6 calibration labels, a model whose points are not in the session, bad options.
TrainingSet BuildTrainingSet(const std::filesystem::path& session, const ShapeModel& model,
                             const std::string& look, const TrainingSetOptions& options = {});

/// The calibrated 3D points of every viseme of a session in the WORLD frame (the four views
/// calibrated by DLT, eq. 1.6; each point triangulated, eq. 1.7), one 3 × point_count matrix
/// per viseme in the model's point order, NaN for a point the session does not have or that
/// is seen in fewer than two views. (The same steps as tracker/build's BuildModel, for the
/// model's points.)
struct TriangulatedSession {
  std::vector<CalibrationResult> calibration;
  std::vector<Eigen::Matrix3Xd> world_points;
  std::vector<int> missing;  ///< per viseme
};
TriangulatedSession TriangulateSession(const SessionData& session, const ShapeModel& model,
                                       const CalibrationOptions& options, bool quiet);

/// MODEL/appearance/<look>/training.tsv: `viseme split jaw1 … lar1 tx ty tz rx ry rz rms_mm`
/// (split = train|test; pose X_world = R(r) X_skull + t, t in mm, r in DEGREES; shortest
/// round-trip numbers).
std::string TrainingTsv(const TrainingSet& set, const ShapeModel& model);
/// MODEL/appearance/<look>/camera.tsv: `camera width height P11 … P34 rms_px`.
std::string CameraTsv(const TrainingSet& set);

}  // namespace plavis::tracker
