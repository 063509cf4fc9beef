// Tests of the virtual speaker's natural video (corpora/speaker/speaker_video.h): determinism
// for a seed, the camera noise's σ, a darker mouth when the jaw is open, beads only in the
// beads look. Expected values come from the options (σ, colours) and from projecting the
// speaker's labelled points with the view's camera, not from the renderer.
//
// DISABLED_WriteDocImagesAndTimings renders the styles as PNGs and prints frames/s:
//   LP_NUM_THREADS=1 taskset -c 0 build/tests/speaker_tests --gtest_also_run_disabled_tests
//     --gtest_filter='NaturalFilm.DISABLED_*'   (one line; PLAVIS_DOC_IMG=<folder>, default
//     /tmp/plavis-doc-img; docs/img/stimuli-styles.png is their montage, docs/STIMULI.md)

#include "corpora/speaker/speaker_video.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "core/error.h"
#include "tracker/model/camera.h"

namespace plavis::speaker {
namespace {

// Camera noise: the mean and sd of the frame's hundreds of thousands of channel differences have
// standard errors of about 0.003; these bounds are several times that.
constexpr double kNoiseMeanTolerance = 0.02;
constexpr double kNoiseSdTolerance = 0.03;
// 3 px/mm against 2 px/mm at the depth where the scale is set; the landmarks lie at other depths,
// so perspective moves the ratio a little.
constexpr double kScaleRatioTolerance = 0.01;
// The texture's mean green level (8-bit): its random blotches, mottling and grain average out over
// 128 × 128 texels to about 1 %.
constexpr double kTextureMeanTolerance = 3;

const VirtualSpeaker& Speaker() {
  static const VirtualSpeaker speaker;
  return speaker;
}

int Index(std::string_view name) {
  const auto& points = Speaker().points();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].name == name) return static_cast<int>(i);
  }
  ADD_FAILURE() << "no point " << name;
  return 0;
}

double Luminance(const core::Rgb& p) { return 0.299 * p.r + 0.587 * p.g + 0.114 * p.b; }

// Mean luminance of the 11 × 11 pixels around the middle of the mouth opening: halfway between
// the inner-contour points at the middle of the upper and lower lips, projected by the view.
double MouthLuminance(const core::Image& image, const stimuli::View& view, const Posture& p) {
  const Eigen::Vector3d mid =
      0.5 * (p.points.col(Index("lip_inner_03")) + p.points.col(Index("lip_inner_09")));
  const Eigen::Vector2d uv = tracker::Project(stimuli::ViewCamera(view).P, mid).value();
  const int cx = static_cast<int>(std::lround(uv.x())), cy = static_cast<int>(std::lround(uv.y()));
  double sum = 0;
  for (int y = cy - 5; y <= cy + 5; ++y) {
    for (int x = cx - 5; x <= cx + 5; ++x) sum += Luminance(image.at(x, y));
  }
  return sum / 121;
}

NaturalOptions Quiet(NaturalOptions::Look look) {
  NaturalOptions o;
  o.look = look;
  o.camera_noise = 0;
  o.texture_size = 256;
  return o;
}

TEST(NaturalFilm, FramesAreDeterministicForASeedAndNoiseDependsOnTheFrame) {
  NaturalOptions options;
  options.texture_size = 256;
  NaturalFilm a(Speaker(), options), b(Speaker(), options);
  const Posture rest = Speaker().Articulate(TargetOf("rest"));
  const core::Image a3 = a.Frame(rest, 3), b3 = b.Frame(rest, 3), a4 = a.Frame(rest, 4);
  ASSERT_EQ(a3.pixels.size(), 384u * 576u);
  int same = 0, differ = 0;
  for (std::size_t i = 0; i < a3.pixels.size(); ++i) {
    same += a3.pixels[i].r == b3.pixels[i].r && a3.pixels[i].g == b3.pixels[i].g &&
            a3.pixels[i].b == b3.pixels[i].b;
    differ += a3.pixels[i].g != a4.pixels[i].g;
  }
  EXPECT_EQ(same, 384 * 576);
  // With σ = 2, P(two independent roundings of v + 2Z agree) ≈ 0.28: most pixels differ.
  EXPECT_GT(differ, 384 * 576 / 2);
}

TEST(NaturalFilm, CameraNoiseHasTheRequestedSigma) {
  NaturalOptions noisy;
  noisy.texture_size = 256;
  NaturalOptions clean;
  clean.texture_size = 256;
  clean.camera_noise = 0;
  NaturalFilm with(Speaker(), noisy), without(Speaker(), clean);
  const Posture rest = Speaker().Articulate(TargetOf("rest"));
  const core::Image n = with.Frame(rest, 0), c = without.Frame(rest, 0);
  double sum = 0, sum2 = 0;
  const std::size_t count = 3 * n.pixels.size();
  for (std::size_t i = 0; i < n.pixels.size(); ++i) {
    for (double d : {n.pixels[i].r - c.pixels[i].r + 0.0, n.pixels[i].g - c.pixels[i].g + 0.0,
                     n.pixels[i].b - c.pixels[i].b + 0.0}) {
      sum += d;
      sum2 += d * d;
    }
  }
  // Rounding 2Z to integers adds 1/12 to the variance: σ = sqrt(4 + 1/12) ≈ 2.02 (no pixel of
  // the frame is within 8 of 0 or 255, so clamping is negligible).
  const double mean = sum / count, sd = std::sqrt(sum2 / count - mean * mean);
  EXPECT_NEAR(mean, 0, kNoiseMeanTolerance);
  EXPECT_NEAR(sd, std::sqrt(4 + 1.0 / 12), kNoiseSdTolerance);
  std::cout << "noise mean " << mean << ", sd " << sd << "\n";
}

TEST(NaturalFilm, OpenJawDarkensTheMouth) {
  NaturalFilm film(Speaker(), Quiet(NaturalOptions::Look::kTeleconference));
  const Posture rest = Speaker().Articulate(TargetOf("rest"));
  const Posture a = Speaker().Articulate(TargetOf("a"));
  const double closed = MouthLuminance(film.Frame(rest, 0), film.view(), rest);
  const double open = MouthLuminance(film.Frame(a, 0), film.view(), a);
  // Closed (3 px/mm: the box is ±1.7 mm): the lips' red around their contact line, luminance
  // 0.43 before lighting; open ([a], about 20 mm): the mouth interior, 0.07 before lighting.
  EXPECT_LT(open, 0.5 * closed) << "open " << open << " closed " << closed;
  std::cout << "mouth luminance: closed " << closed << ", open " << open << "\n";
}

TEST(NaturalFilm, BeadsShowOnlyInTheBeadsLook) {
  NaturalFilm beads(Speaker(), Quiet(NaturalOptions::Look::kBeads));
  NaturalOptions tele_options = Quiet(NaturalOptions::Look::kTeleconference);
  tele_options.view = beads.view();  // same framing: only the beads differ
  NaturalFilm tele(Speaker(), tele_options);
  const Posture rest = Speaker().Articulate(TargetOf("rest"));
  const core::Image with = beads.Frame(rest, 0), without = tele.Frame(rest, 0);
  const core::Rgb colour = NaturalOptions{}.bead_colour;
  auto is_bead = [&](const core::Rgb& p) {
    return p.r == colour.r && p.g == colour.g && p.b == colour.b;
  };
  // The pixel under every visible bead's projected centre is the bead's colour (discs of 6 px
  // at 2 px/mm, flat colour, box-filtered over identical sub-pixels).
  const std::vector<stimuli::Bead> visible = beads.VisibleBeads(rest);
  ASSERT_GT(visible.size(), 150u);
  const tracker::Camera camera = stimuli::ViewCamera(beads.view());
  int hit = 0;
  for (const stimuli::Bead& b : visible) {
    const Eigen::Vector2d uv = tracker::Project(camera.P, b.position).value();
    hit += is_bead(
        with.at(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y()))));
  }
  // A few beads near the silhouette or behind the nose are hidden by the face.
  EXPECT_GT(hit, 0.9 * visible.size());
  std::cout << hit << " of " << visible.size() << " visible beads show their colour\n";
  int bead_pixels = 0;
  for (const core::Rgb& p : without.pixels) bead_pixels += is_bead(p);
  EXPECT_EQ(bead_pixels, 0);
  EXPECT_TRUE(tele.VisibleBeads(rest).empty());
}

// Projects a labelled point of the rest posture with a view's camera.
Eigen::Vector2d Pixel(const stimuli::View& view, std::string_view name) {
  const Posture rest = Speaker().Articulate(TargetOf("rest"));
  return tracker::Project(stimuli::ViewCamera(view).P, rest.points.col(Index(name))).value();
}

TEST(NaturalFilm, PresentationViewFramesTheWholeFace) {
  // Fig. 5.2: from the forehead to the chin and the top of the neck, the cheeks inside, with a
  // margin of 20 px; the face turned −10° puts the nose tip left of the nose bridge.
  const stimuli::View view = PresentationView();
  for (const char* name :
       {"forehead_c", "menton", "zygion_l", "zygion_r", "under_chin_00", "temple_l", "temple_r"}) {
    const Eigen::Vector2d uv = Pixel(view, name);
    EXPECT_GT(uv.x(), 20) << name;
    EXPECT_LT(uv.x(), view.width - 20) << name;
    EXPECT_GT(uv.y(), 20) << name;
    EXPECT_LT(uv.y(), view.height - 20) << name;
  }
  EXPECT_LT(Pixel(view, "pronasale").x(), Pixel(view, "nasion").x() - 5);
  // The closer teleconference framing keeps brows and chin, and is 1.5 times larger.
  const stimuli::View tele = TeleconferenceView();
  for (const char* name : {"brow_l", "brow_r", "menton"}) {
    const Eigen::Vector2d uv = Pixel(tele, name);
    EXPECT_GT(uv.y(), 20) << name;
    EXPECT_LT(uv.y(), tele.height - 20) << name;
  }
  const double presentation_height = Pixel(view, "menton").y() - Pixel(view, "nasion").y();
  const double tele_height = Pixel(tele, "menton").y() - Pixel(tele, "nasion").y();
  EXPECT_NEAR(tele_height / presentation_height, 1.5, kScaleRatioTolerance);
}

TEST(NaturalFilm, SkinTextureIsSeededAndSubtle) {
  NaturalOptions options = Quiet(NaturalOptions::Look::kBeads);
  options.texture_size = 128;
  const NaturalFilm a(Speaker(), options), b(Speaker(), options);
  options.seed = 7;
  const NaturalFilm c(Speaker(), options);
  ASSERT_EQ(a.texture().width, 128);
  int same_ab = 0, same_ac = 0, min_g = 255, max_g = 0;
  double sum_g = 0;
  for (std::size_t i = 0; i < a.texture().pixels.size(); ++i) {
    const core::Rgb p = a.texture().pixels[i];
    same_ab += p.g == b.texture().pixels[i].g;
    same_ac += p.g == c.texture().pixels[i].g;
    sum_g += p.g;
    min_g = std::min<int>(min_g, p.g);
    max_g = std::max<int>(max_g, p.g);
  }
  EXPECT_EQ(same_ab, 128 * 128);
  EXPECT_LT(same_ac, 128 * 128 / 2);
  // A multiplier near 0.93 (237/255): blotches, mottling and grain within ±7 %, pores −8 %.
  EXPECT_NEAR(sum_g / (128 * 128), 0.93 * 255, kTextureMeanTolerance);
  EXPECT_GE(min_g, static_cast<int>(0.75 * 255));
  EXPECT_LE(max_g, 255);
  EXPECT_GT(max_g - min_g, 15);  // not flat
}

TEST(NaturalFilm, MaterialsHaveCrispColours) {
  // Lips are red (r > 2 g), teeth and sclera near white, the pupil near black.
  EXPECT_GT(MaterialColour(Material::kLip).x(), 2 * MaterialColour(Material::kLip).y());
  EXPECT_GT(MaterialColour(Material::kSclera).minCoeff(), 0.85f);
  EXPECT_LT(MaterialColour(Material::kPupil).maxCoeff(), 0.05f);
}

TEST(NaturalFilm, BadOptionsAndForeignPosturesAreInputErrors) {
  NaturalOptions options;
  options.supersample = 5;
  EXPECT_THROW(NaturalFilm(Speaker(), options), core::InputError);
  options = Quiet(NaturalOptions::Look::kBeads);
  NaturalFilm film(Speaker(), options);
  Posture wrong = Speaker().Articulate(TargetOf("rest"));
  wrong.mesh.vertices.conservativeResize(3, 10);
  EXPECT_THROW(film.Frame(wrong, 0), core::InputError);
}

TEST(WorldPointLight, DrawsOnlyFacingUnhiddenPoints) {
  stimuli::Renderer renderer;
  const Posture rest = Speaker().Articulate(TargetOf("rest"));
  const core::Image image = WorldPointLight(renderer, Speaker(), rest);
  // Every lit pixel is white and there are at most 4 per drawn point: bounded by the points
  // that face the camera plus the two incisor points (hidden behind the closed lips).
  const Eigen::Vector3d camera = stimuli::ViewCameraPosition(renderer.view());
  int facing = 0;
  for (Eigen::Index i = 0; i < rest.points.cols(); ++i) {
    facing += rest.normals.col(i).dot(camera - rest.points.col(i)) > 0;
  }
  int lit = 0;
  for (const core::Rgb& p : image.pixels) lit += p.r > 0;
  EXPECT_GT(lit, 4 * facing / 2);
  EXPECT_LE(lit, 4 * facing);
  std::cout << lit << " lit pixels, " << facing << " facing points\n";
}

void Save(const std::filesystem::path& dir, const std::string& name, const core::Image& image) {
  core::WritePng(dir / ("stimuli-" + name + ".png"), image);
}

TEST(NaturalFilm, DISABLED_WriteDocImagesAndTimings) {
  const char* env = std::getenv("PLAVIS_DOC_IMG");
  const std::filesystem::path dir = env ? env : "/tmp/plavis-doc-img";
  std::filesystem::create_directories(dir);
  NaturalFilm beads(Speaker(), {});
  NaturalOptions tele_options;
  tele_options.look = NaturalOptions::Look::kTeleconference;
  NaturalFilm tele(Speaker(), tele_options);
  stimuli::Renderer renderer;
  stimuli::PointLightOptions classic;
  classic.layout = stimuli::PointLightOptions::Layout::kClassic;
  std::vector<Posture> postures;
  for (const std::string v : {"rest", "a", "u", "ibi"}) {
    const Posture p = Speaker().Articulate(TargetOf(v));
    Save(dir, "pointlight-" + v, WorldPointLight(renderer, Speaker(), p));
    Save(dir, "classic-" + v, WorldPointLight(renderer, Speaker(), p, classic));
    Save(dir, "gouraud-" + v, renderer.Gouraud(PostureRenderMesh(p)));
    Save(dir, "beads-" + v, beads.Frame(p, 0));
    Save(dir, "teleconference-" + v, tele.Frame(p, 0));
    postures.push_back(p);
  }
  auto time = [&](const std::string& style, auto&& render) {
    constexpr int kFrames = 40;
    const auto start = std::chrono::steady_clock::now();
    for (int f = 0; f < kFrames; ++f) render(postures[f % postures.size()], f);
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << style << ": " << kFrames / s << " frames/s (" << renderer.backend() << ", "
              << renderer.view().width << "x" << renderer.view().height << ")\n";
  };
  time("point-light", [&](const Posture& p, int) { WorldPointLight(renderer, Speaker(), p); });
  time("point-light classic",
       [&](const Posture& p, int) { WorldPointLight(renderer, Speaker(), p, classic); });
  time("Gouraud", [&](const Posture& p, int) { renderer.Gouraud(PostureRenderMesh(p)); });
  time("natural beads", [&](const Posture& p, int f) { beads.Frame(p, f); });
  time("natural teleconference", [&](const Posture& p, int f) { tele.Frame(p, f); });
  time("articulate (world posture, not rendering)",
       [&](const Posture&, int f) { Speaker().Articulate(TargetOf(f % 2 ? "a" : "u")); });
}

}  // namespace
}  // namespace plavis::speaker
