// Tests of the articulatory targets of the French visemes (corpora/speaker/phoneme_targets.cc)
// against thesis section 1.2 and the speaker's targets of docs/SPEAKER.md.

#include <gtest/gtest.h>

#include <algorithm>

#include <Eigen/Dense>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <set>
#include <string>

#include "core/error.h"
#include "corpora/speaker/virtual_speaker.h"

namespace plavis::speaker {
namespace {

// "As" or "like" another phoneme (docs/SPEAKER.md, "The speaker's targets"): within less than
// half the 2.5° step between two vowel heights (3, 5.5, 8 and 11.5° for [i e E a]), and for [a~]
// within half the 3.5° step from open-mid to open; lip rounding (−1 spread … +1 rounded) within
// 0.1; the [i]-like release of [J] spreads its lips by up to 0.35.
constexpr double kAlikeJaw_deg = 1.0;
constexpr double kOpenNasalJaw_deg = 1.5;
constexpr double kAlikeRounding = 0.1;
constexpr double kJRoundingTolerance = 0.35;
// [N] takes [g]'s jaw by construction: double rounding only.
constexpr double kDoubleRounding_deg = 1e-12;

Eigen::VectorXd AsVector(const Controls& c) {
  Eigen::VectorXd v(8);
  v << c.jaw_open_deg, c.jaw_protrusion_mm, c.lip_rounding, c.lip_protrusion_mm,
      c.lower_lip_raise_mm, c.upper_lip_raise_mm, c.smile, c.larynx_mm;
  return v;
}

TEST(PhonemeTargets, ThesisVisemesAreTheFourteenVowelsAndFiftyFourConsonants) {
  const auto v = ThesisVisemes();
  ASSERT_EQ(v.size(), 68u);
  EXPECT_EQ(std::set<std::string>(v.begin(), v.end()).size(), 68u);
  const std::set<std::string> vowels = {"i", "e", "E", "a",  "o",  "O",  "u",
                                        "y", "2", "9", "a~", "e~", "o~", "9~"};
  for (int k = 0; k < 14; ++k) EXPECT_TRUE(vowels.count(v[k])) << v[k];
  const std::string consonants = "ptkbdgfvszSZRlmnDT";
  int in_context[3] = {0, 0, 0};
  for (int k = 14; k < 68; ++k) {
    ASSERT_EQ(v[k].size(), 3u) << v[k];
    EXPECT_EQ(v[k][0], v[k][2]) << v[k];  // symmetric VCV
    EXPECT_NE(consonants.find(v[k][1]), std::string::npos) << v[k];
    const std::string ctx = v[k].substr(0, 1);
    in_context[ctx == "i" ? 0 : ctx == "a" ? 1 : 2] += ctx == "i" || ctx == "a" || ctx == "u";
  }
  EXPECT_EQ(in_context[0] + in_context[1] + in_context[2], 54);
  for (const auto& label : v) EXPECT_NO_THROW(TargetOf(label)) << label;
  // The corpus's 14 + 18, then what running speech adds: @, j w H, J N.
  EXPECT_EQ(KnownPhonemes().size(), 14u + 18u + 1u + 3u + 2u);
  for (const char* p : {"@", "j", "w", "H", "J", "N"}) {
    EXPECT_NE(std::find(KnownPhonemes().begin(), KnownPhonemes().end(), p), KnownPhonemes().end());
    EXPECT_EQ(std::count(v.begin(), v.end(), p), 0) << p;  // not in the model's corpus
  }
}

TEST(PhonemeTargets, RunningSpeechPhonemesFollowTheirPhonetics) {
  // docs/SPEAKER.md ("The speaker's targets", "Running speech"): the semi-vowels [j w H] as their
  // vowels [i u y] but closer (a higher jaw) with the same lip shape (spread / rounded, at least as
  // much); the schwa like [2] and [9]: rounded, its jaw between theirs; [J] like [n] (a small jaw
  // opening, the lips from the vowel), [N] like [g] (following the vowel's jaw).
  const std::pair<const char*, const char*> glides[] = {{"j", "i"}, {"w", "u"}, {"H", "y"}};
  for (const auto& [glide, vowel] : glides) {
    EXPECT_LT(TargetOf(glide).jaw_open_deg, TargetOf(vowel).jaw_open_deg) << glide;
    EXPECT_GE(TargetOf(glide).jaw_open_deg, 1.0) << glide;
    EXPECT_GE(std::abs(TargetOf(glide).lip_rounding), std::abs(TargetOf(vowel).lip_rounding))
        << glide;
    EXPECT_GT(TargetOf(glide).lip_rounding * TargetOf(vowel).lip_rounding, 0) << glide;
    EXPECT_EQ(ClassOf(glide), PhonemeClass::kSemivowel);
    EXPECT_EQ(ContextVowel(glide), vowel);
  }
  const Controls schwa = TargetOf("@");
  EXPECT_GT(schwa.jaw_open_deg, TargetOf("2").jaw_open_deg);
  EXPECT_LT(schwa.jaw_open_deg, TargetOf("9").jaw_open_deg);
  EXPECT_GE(schwa.lip_rounding, 0.5);
  EXPECT_EQ(ClassOf("@"), PhonemeClass::kVowel);
  for (const char* v : {"i", "a", "u", "@"}) {
    const std::string V(v);
    // [J]: the jaw within 1° of [n]'s in the same context, lips close to the vowel's.
    EXPECT_NEAR(TargetOf(V + "J" + V).jaw_open_deg, TargetOf(V + "n" + V).jaw_open_deg,
                kAlikeJaw_deg)
        << v;
    EXPECT_NEAR(TargetOf(V + "J" + V).lip_rounding, TargetOf(V).lip_rounding, kJRoundingTolerance)
        << v;
    // [N]: the jaw of [g].
    EXPECT_NEAR(TargetOf(V + "N" + V).jaw_open_deg, TargetOf(V + "g" + V).jaw_open_deg,
                kDoubleRounding_deg)
        << v;
  }
  EXPECT_EQ(ClassOf("J"), PhonemeClass::kConsonant);
  EXPECT_EQ(ClassOf("N"), PhonemeClass::kConsonant);
  EXPECT_FALSE(ClassOf("x").has_value());
  EXPECT_THROW(ContextVowel("p"), core::InputError);
}

TEST(PhonemeTargets, UnknownLabelsThrowAndListTheKnownPhonemes) {
  for (const char* bad : {"xyz", "abi", "aXa", "", "ab", "restt"}) {
    try {
      TargetOf(bad);
      ADD_FAILURE() << "no exception for '" << bad << "'";
    } catch (const core::InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(std::string("'") + bad + "'"), std::string::npos) << what;
      for (const char* known : {" i ", " a~ ", " S ", " R ", " T ", "rest", "preph"}) {
        EXPECT_NE(what.find(known), std::string::npos) << known << " in " << what;
      }
    }
  }
  EXPECT_NO_THROW(TargetOf("a~pa~"));
  EXPECT_NO_THROW(TargetOf("2k2"));
  EXPECT_NO_THROW(TargetOf("preph"));
}

TEST(PhonemeTargets, JawHeightFollowsVowelHeight) {
  const auto jaw = [](const char* v) { return TargetOf(v).jaw_open_deg; };
  for (const char* close : {"i", "y", "u"}) {
    for (const char* close_mid : {"e", "2", "o"}) {
      EXPECT_LT(jaw(close), jaw(close_mid)) << close << " " << close_mid;
      for (const char* open_mid : {"E", "9", "O"}) {
        EXPECT_LT(jaw(close_mid), jaw(open_mid)) << close_mid << " " << open_mid;
        EXPECT_LT(jaw(open_mid), jaw("a")) << open_mid;
      }
    }
  }
  // Nasal vowels as their oral counterparts.
  EXPECT_NEAR(jaw("a~"), jaw("a"), kOpenNasalJaw_deg);
  EXPECT_NEAR(jaw("e~"), jaw("E"), kAlikeJaw_deg);
  EXPECT_NEAR(jaw("9~"), jaw("9"), kAlikeJaw_deg);
  EXPECT_NEAR(TargetOf("o~").lip_rounding, TargetOf("o").lip_rounding, kAlikeRounding);
  // Rounded vs spread.
  EXPECT_GT(TargetOf("u").lip_rounding, 0.9);
  EXPECT_GT(TargetOf("y").lip_rounding, 0.9);
  EXPECT_LT(TargetOf("i").lip_rounding, -0.9);
}

TEST(PhonemeTargets, ConsonantsCoarticulateWithTheVowel) {
  // [t d n l s z] keep the vowel's lips and a small jaw opening.
  EXPECT_LT(TargetOf("iti").lip_rounding, -0.5);
  EXPECT_GT(TargetOf("utu").lip_rounding, 0.5);
  EXPECT_LT(TargetOf("asa").jaw_open_deg, 5);
  EXPECT_LT(TargetOf("ala").jaw_open_deg, TargetOf("a").jaw_open_deg);
  // [k g R] follow the vowel most.
  EXPECT_GT(TargetOf("aka").jaw_open_deg, 0.75 * TargetOf("a").jaw_open_deg);
  EXPECT_NEAR(TargetOf("uRu").lip_rounding, TargetOf("u").lip_rounding, kAlikeRounding);
  // [S Z] round and protrude whatever the vowel.
  for (const char* v : {"iSi", "aZa", "uSu"}) {
    EXPECT_GE(TargetOf(v).lip_rounding, 0.55) << v;
    EXPECT_GT(TargetOf(v).lip_protrusion_mm, 2) << v;
  }
  // [f v] raise the lower lip with the jaw slightly retracted; [p b m] raise it to close.
  for (const char* v : {"ifi", "ava", "ufu"}) {
    EXPECT_GT(TargetOf(v).lower_lip_raise_mm, 1) << v;
    EXPECT_LT(TargetOf(v).jaw_protrusion_mm, 0) << v;
  }
  EXPECT_GT(TargetOf("aba").lower_lip_raise_mm, TargetOf("ibi").lower_lip_raise_mm);
  EXPECT_LT(TargetOf("aba").jaw_open_deg, TargetOf("a").jaw_open_deg);
}

TEST(PhonemeTargets, ControlsAreOnlyWeaklyCorrelatedAcrossTheVisemes) {
  // So that a guided factor analysis can tell them apart (thesis 1.5: uncorrelated factors).
  const auto visemes = ThesisVisemes();
  Eigen::MatrixXd c(68, 8);
  for (int k = 0; k < 68; ++k) c.row(k) = AsVector(TargetOf(visemes[k])).transpose();
  const Eigen::MatrixXd centred = c.rowwise() - c.colwise().mean();
  const Eigen::VectorXd sd = (centred.colwise().squaredNorm() / 67.0).cwiseSqrt();
  const Eigen::MatrixXd corr =
      (centred.transpose() * centred / 67.0).array() / (sd * sd.transpose()).array();
  const char* names[8] = {"jaw",       "jaw_prot", "rounding", "lip_prot",
                          "low_raise", "up_raise", "smile",    "larynx"};
  std::cout << "[ speaker ] correlation of the controls over the 68 visemes\n"
            << std::fixed << std::setprecision(2);
  for (int i = 0; i < 8; ++i) {
    std::cout << "  " << std::setw(9) << names[i];
    for (int j = 0; j < 8; ++j) std::cout << std::setw(7) << corr(i, j);
    std::cout << "\n";
  }
  for (int i = 0; i < 8; ++i) {
    EXPECT_GT(sd(i), 0.1) << names[i] << " must vary across the visemes";
    for (int j = 0; j < i; ++j) EXPECT_LT(std::abs(corr(i, j)), 0.4) << names[i] << "-" << names[j];
  }
}

TEST(PhonemeTargets, TargetsStayInTheSpeechRanges) {
  for (const auto& v : ThesisVisemes()) {
    const Controls c = TargetOf(v);
    EXPECT_GE(c.jaw_open_deg, 0) << v;
    EXPECT_LE(c.jaw_open_deg, 13) << v;
    EXPECT_LE(std::abs(c.jaw_protrusion_mm), 3) << v;
    EXPECT_LE(std::abs(c.lip_rounding), 1) << v;
    EXPECT_GE(c.smile, 0) << v;
    EXPECT_LE(c.smile, 1) << v;
    EXPECT_LE(std::abs(c.larynx_mm), 8) << v;
  }
}

}  // namespace
}  // namespace plavis::speaker
