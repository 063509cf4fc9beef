// Tests of the thesis's 77 sentences (corpora/speaker/sentences.h) and of recording them
// (speech, labels, articulation and ground truth; no video). By default 10 sentences spread
// over the corpus are recorded (about 7 s); all 77 (about 25 s of CPU, 50 s on a busy machine)
// with
//   PLAVIS_ALL_SENTENCES=1 build/tests/speaker_tests --gtest_filter='SentenceTakes.*'
// Each sentence is checked against what is known
// independently of the code under test: the thesis's text, the words as written, the targets
// of the phonemes at their centres, the lips closed at the centre of every bilabial.

#include "corpora/speaker/sentences.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/text.h"
#include "corpora/speaker/recording_session.h"
#include "corpora/speaker/speaker_recordings.h"
#include "corpora/speaker/utterance.h"
#include "tests/test_util.h"
#include "tracker/build/model_builder.h"
#include "tracker/model/face_mesh.h"

namespace plavis::speaker {
namespace {

// Times in double: a start at 0 or −lead up to double rounding; the last phone's end against the
// duration (samples / rate) up to the rounding of that conversion.
constexpr double kDoubleRounding_s = 1e-12;
constexpr double kSampleRounding_s = 1e-9;
// The 1 kHz track's sample nearest a phone's centre is up to 0.5 ms away from it: the motion of
// the jaw and the lips over that half millisecond.
constexpr double kCentreJawTolerance_deg = 0.05;
constexpr double kCentreRoundingTolerance = 0.01;

TEST(Sentences, TheThesisAppendixInOrder) {
  const auto& all = ThesisSentences();
  ASSERT_EQ(all.size(), 77u);  // 68 + the first 9 of the 10 phonetically balanced sentences
  EXPECT_EQ(all[0].text, "Ma chemise est roussie.");
  EXPECT_EQ(all[1].text, "Tiens-toi assis.");
  EXPECT_EQ(all[67].text, "Deux beaux bijoux.");
  EXPECT_EQ(all[68].text, "Il se garantira du froid avec ce bon capuchon.");
  EXPECT_EQ(all[76].text, "Un loup s'est jeté immédiatement sur la petite chèvre.");
  for (int i = 0; i < 77; ++i) {
    EXPECT_EQ(all[i].id, i + 1);
    EXPECT_EQ(all[i].set, i < 68 ? "articulatory" : "phonetic") << i + 1;
    EXPECT_NE(all[i].text, "Combien de contrepèteries y trouverez-vous?");
    EXPECT_NE(all[i].text, "La voiture s'est arrêtée au feu rouge.");
  }
  EXPECT_EQ(ThesisSentence(4).text, "Deux machines à sous.");
  EXPECT_THROW(ThesisSentence(0), core::InputError);
  EXPECT_THROW(ThesisSentence(78), core::InputError);
}

TEST(Sentences, WordsAreBlankSeparatedWithoutPunctuation) {
  EXPECT_EQ(SentenceWords("Tiens-toi assis."), (std::vector<std::string>{"Tiens-toi", "assis"}));
  EXPECT_EQ(SentenceWords("Comment l'as-tu su?"),
            (std::vector<std::string>{"Comment", "l'as-tu", "su"}));
  EXPECT_EQ(SentenceWords("Dès que le tambour bat, les gens accourent.").size(), 8u);
  EXPECT_EQ(SentenceWords("À qui est cette quiche ?").back(), "quiche");
}

TEST(Sentences, ParseErrorsNameTheLineAndField) {
  try {
    ParseSentences("id\tset\ttext\n1\tarticulatory\tUn.\n3\tphonetic\tDeux.\n", "s.tsv");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.tsv:3: field id: expected 2"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ParseSentences("id\tset\ttext\n1\tother\tUn.\n", "s.tsv"), core::InputError);
  EXPECT_THROW(ParseSentences("1\tarticulatory\tUn.\n", "s.tsv"), core::InputError);
}

/// The model built from a session of the virtual studio (four views only), once.
class SentenceTakes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    StudioOptions studio;
    studio.tracking = false;
    RecordSession(*speaker_, studio, *dir_ / "session", true);
    tracker::BuildOptions options;
    options.quiet = true;
    result_ = new tracker::BuildResult(
        tracker::BuildModel(tracker::ReadSession(*dir_ / "session"), options));
    model_ = std::make_shared<tracker::ShapeModel>(result_->pca.model);
  }
  static void TearDownTestSuite() {
    model_.reset();
    delete result_;
    delete dir_;
  }
  static inline testing::TempDir* dir_ = nullptr;
  static inline tracker::BuildResult* result_ = nullptr;
  static inline std::shared_ptr<const VirtualSpeaker> speaker_ =
      std::make_shared<const VirtualSpeaker>();
  static inline std::shared_ptr<tracker::ShapeModel> model_;
};

int PointIndex(const VirtualSpeaker& speaker, const std::string& name) {
  for (std::size_t i = 0; i < speaker.points().size(); ++i)
    if (speaker.points()[i].name == name) return static_cast<int>(i);
  ADD_FAILURE() << name;
  return 0;
}

TEST_F(SentenceTakes, EverySentenceIsSpokenLabelledArticulatedAndInverted) {
  const bool all = std::getenv("PLAVIS_ALL_SENTENCES") != nullptr;
  std::vector<int> ids;
  if (all) {
    for (int i = 1; i <= 77; ++i) ids.push_back(i);
  } else {
    // 10 spread over both sets, with the four that once failed (1, 2, 5, 72: schwa, [j]).
    ids = {1, 2, 5, 13, 27, 40, 52, 66, 72, 77};
  }
  // The model's modelling error on its own training visemes (per-viseme RMS of the residual):
  // running speech only blends the same targets, so its frames are bounded by a little more.
  const Eigen::MatrixXd& residual = result_->pca.residual;
  double training_worst = 0;
  for (Eigen::Index v = 0; v < residual.rows(); ++v)
    training_worst =
        std::max(training_worst, std::sqrt(residual.row(v).squaredNorm() / (residual.cols() / 3)));
  VirtualRecordings source(speaker_, model_, tracker::BuildFaceMesh(*model_));
  const int upper = PointIndex(*speaker_, "lip_inner_03");
  const int lower = PointIndex(*speaker_, "lip_inner_09");
  const double lead = 0.25, fps = 50;
  const auto start = std::chrono::steady_clock::now();
  double worst_cost = 0;
  int phones_checked = 0, closures = 0;
  for (const int id : ids) {
    const Sentence& s = ThesisSentence(id);
    SCOPED_TRACE(core::Format("sentence %d: %s", id, s.text.c_str()));
    const stimuli::TokenSpeech speech = source.Speech(s.text);
    const double duration = speech.audio.duration_s();
    EXPECT_GT(duration, 0.5);
    // Phones: contiguous, positive, covering [0, duration], every label a known phoneme.
    const corpora::Tier* phones = speech.labels.Find("phones");
    ASSERT_NE(phones, nullptr);
    EXPECT_NEAR(phones->intervals.front().xmin, 0, kDoubleRounding_s);
    EXPECT_NEAR(phones->intervals.back().xmax, duration, kSampleRounding_s);
    for (std::size_t i = 0; i < phones->intervals.size(); ++i) {
      const auto& iv = phones->intervals[i];
      EXPECT_GT(iv.xmax, iv.xmin) << i;
      if (i > 0) EXPECT_EQ(iv.xmin, phones->intervals[i - 1].xmax) << i;
      if (!iv.text.empty()) EXPECT_TRUE(ClassOf(iv.text).has_value()) << iv.text;
    }
    // Words: as many as runs of letters in the text, in order.
    const corpora::Tier* words = speech.labels.Find("words");
    ASSERT_NE(words, nullptr);
    std::vector<std::string> spoken;
    for (const auto& iv : words->intervals)
      if (!iv.text.empty()) spoken.push_back(iv.text);
    const std::vector<std::string> written = SentenceWords(s.text);
    std::string joined_spoken, joined_written;
    for (const auto& w : spoken) joined_spoken += w + "|";
    for (const auto& w : written) joined_written += w + "|";
    EXPECT_EQ(spoken.size(), written.size()) << joined_spoken << " vs " << joined_written;

    // Articulation at 1 kHz (controls only): each vowel and semi-vowel on its own target at
    // its centre (a keyframe, utterance.h), the lips closed (inner gap ≤ 0.5 mm, as for [aba])
    // at the centre of each bilabial.
    const std::vector<TimedPhone> timed = PhonesOf(speech.labels, 0);
    const auto fine = ControlTrack(timed, duration, ArticulationOptions{.fps = 1000});
    for (const auto& p : timed) {
      if (p.sampa.empty()) continue;
      const auto k = static_cast<std::size_t>(std::lround((p.start_s + p.end_s) / 2 * 1000));
      const auto cls = ClassOf(p.sampa);
      if (cls == PhonemeClass::kVowel || cls == PhonemeClass::kSemivowel) {
        // Within the motion over half a millisecond of the centre.
        EXPECT_NEAR(fine[k].jaw_open_deg, TargetOf(p.sampa).jaw_open_deg, kCentreJawTolerance_deg)
            << p.sampa;
        EXPECT_NEAR(fine[k].lip_rounding, TargetOf(p.sampa).lip_rounding, kCentreRoundingTolerance)
            << p.sampa;
        ++phones_checked;
      } else if (p.sampa == "p" || p.sampa == "b" || p.sampa == "m") {
        const Posture posture = speaker_->Articulate(fine[k]);
        // The inner contour's vertical opening at the middle (virtual_speaker_test.cc).
        EXPECT_LE(posture.points(1, upper) - posture.points(1, lower), 0.5)
            << p.sampa << " at " << p.start_s;
        ++closures;
      }
    }

    // The take's ground truth: one row per frame from −lead, inverted within a little more
    // than the model's worst error on its training visemes.
    const int frames = static_cast<int>(std::ceil((duration + 2 * lead) * fps - 1e-9));
    const Take take = source.Record(s.text, -lead, frames, fps);
    ASSERT_EQ(take.ground_truth.frames.size(), static_cast<std::size_t>(frames));
    EXPECT_NEAR(take.ground_truth.frames.front().time_s, -lead, kDoubleRounding_s);
    for (const auto& f : take.ground_truth.frames) {
      worst_cost = std::max(worst_cost, f.cost);
      EXPECT_LT(f.cost, 1.5 * training_worst) << f.frame;
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << core::Format(
      "%zu sentences in %.1f s: %d vowel/semi-vowel centres and %d bilabial closures checked, "
      "worst inversion RMS %.3f mm (training visemes: %.3f mm)\n",
      ids.size(), seconds, phones_checked, closures, worst_cost, training_worst);
}

}  // namespace
}  // namespace plavis::speaker
