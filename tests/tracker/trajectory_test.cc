// Tests of the parameter trajectory TSV (tracker/model/trajectory.h): layout, units, round
// trip, frame rate and the errors of the reader.

#include "tracker/model/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::tracker {
namespace {

// A frame rate from times k / 50 in double: exact up to double rounding (about 1e-14 Hz).
constexpr double kDoubleRounding_hz = 1e-9;

const std::string kHeader = "time_s\tframe\tjaw1\tlips1\ttx\tty\ttz\trx\try\trz\tcost\tevals\n";

std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

Trajectory TwoFrames() {
  Trajectory t;
  t.parameters = {"jaw1", "lips1"};
  TrajectoryFrame a;
  a.time_s = 0;
  a.frame = 0;
  a.alpha = Eigen::Vector2d(1.5, -0.25);
  a.pose.t = Eigen::Vector3d(1, -2, 0.125);
  a.pose.r = Eigen::Vector3d(std::numbers::pi / 2, 0, -std::numbers::pi / 4);  // 90°, 0, −45°
  a.cost = 0.375;
  a.evals = 12;
  TrajectoryFrame b = a;
  b.time_s = 0.02;
  b.frame = 1;
  b.cost = std::nan("");
  b.evals = 0;
  t.frames = {a, b};
  return t;
}

TEST(Trajectory, WritesTheDocumentedColumnsWithAnglesInDegrees) {
  testing::TempDir dir;
  WriteTrajectory(TwoFrames(), dir / "t.tsv");
  EXPECT_EQ(ReadAll(dir / "t.tsv"), kHeader +
                                        "0\t0\t1.5\t-0.25\t1\t-2\t0.125\t90\t0\t-45\t0.375\t12\n"
                                        "0.02\t1\t1.5\t-0.25\t1\t-2\t0.125\t90\t0\t-45\tnan\t0\n");
}

TEST(Trajectory, RoundTripKeepsValuesAndNanCost) {
  testing::TempDir dir;
  const Trajectory t = TwoFrames();
  WriteTrajectory(t, dir / "t.tsv");
  const Trajectory back = ReadTrajectory(dir / "t.tsv", {"jaw1", "lips1"});
  ASSERT_EQ(back.parameters, t.parameters);
  ASSERT_EQ(back.frames.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(back.frames[k].time_s, t.frames[k].time_s);
    EXPECT_EQ(back.frames[k].frame, t.frames[k].frame);
    EXPECT_EQ(back.frames[k].alpha, t.frames[k].alpha);
    EXPECT_EQ(back.frames[k].pose.t, t.frames[k].pose.t);
    EXPECT_TRUE(testing::MatrixNear(back.frames[k].pose.r, t.frames[k].pose.r, 1e-15));
    EXPECT_EQ(back.frames[k].evals, t.frames[k].evals);
  }
  EXPECT_EQ(back.frames[0].cost, 0.375);
  EXPECT_TRUE(std::isnan(back.frames[1].cost));
}

TEST(Trajectory, FrameRateIsExactAndChecked) {
  Trajectory t;
  t.parameters = {"jaw1"};
  for (int k = 0; k < 100; ++k) {
    TrajectoryFrame f;
    f.time_s = k / 50.0;
    f.frame = k;
    f.alpha = Eigen::VectorXd::Zero(1);
    t.frames.push_back(f);
  }
  EXPECT_NEAR(t.FrameRate(), 50.0, kDoubleRounding_hz);
  t.frames[40].time_s += 0.001;  // 1 ms late
  try {
    t.FrameRate();
    ADD_FAILURE() << "no error for a late frame";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 40 "), std::string::npos) << e.what();
  }
  t.frames.resize(1);
  EXPECT_THROW(t.FrameRate(), core::InputError);
}

TEST(Trajectory, ReaderErrorsNameFileLineAndColumn) {
  testing::TempDir dir;
  const std::string file = (dir / "t.tsv").string();
  const std::string row = "0\t0\t1\t2\t0\t0\t0\t0\t0\t0\tnan\t0\n";
  const auto message = [&](const std::string& text, std::vector<std::string> expected = {}) {
    testing::WriteText(dir / "t.tsv", text);
    try {
      ReadTrajectory(dir / "t.tsv", expected);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(kHeader + "# comment\n" + row + "0.02\t1\tnan\t2\t0\t0\t0\t0\t0\t0\t1\t3\n"),
            file + ":4: column 'jaw1': 'nan' is not a finite number");
  EXPECT_EQ(message(kHeader + "0\t0\t1\t2\t0\n"),
            file + ":2: 5 fields, expected 12 (one per header column)");
  EXPECT_EQ(message(kHeader + row + row),
            file + ":3: column 'time_s': time 0 s does not increase (previous frame at 0 s)");
  EXPECT_EQ(message(kHeader + "0\t0\t1\t2\t0\t0\t0\t0\t0\t0\t1\t-3\n"),
            file + ":2: column 'evals': '-3' is not a non-negative integer");
  EXPECT_EQ(message("time\tframe\tjaw1\tlips1\ttx\tty\ttz\trx\try\trz\tcost\tevals\n"),
            file +
                ":1: column 'time': unknown header column at position 1; expected the "
                "columns time_s frame <parameters> tx ty tz rx ry rz cost evals");
  EXPECT_EQ(message("time_s\tframe\tjaw1\tlips1\ttx\tty\ttz\trx\try\trz\tcost\tevaluations\n"),
            file +
                ":1: column 'evaluations': unknown header column (expected 'evals' at "
                "position 12); expected the columns time_s frame <parameters> tx ty tz rx "
                "ry rz cost evals");
  EXPECT_EQ(message(kHeader, {"jaw1", "lips2"}),
            file + ":1: parameter columns are jaw1 lips1; expected the model's jaw1 lips2");
  EXPECT_EQ(message(""), file + ": empty trajectory file (no header)");
}

}  // namespace
}  // namespace plavis::tracker
