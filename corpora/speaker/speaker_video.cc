// The natural video of the virtual speaker (speaker_video.h).

#include "corpora/speaker/speaker_video.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "core/error.h"
#include "core/random.h"
#include "tracker/model/point_groups.h"

namespace plavis::speaker {
namespace {

// Bilinear value noise on a lattice of `cells` × `cells` random values in [−1, 1] (smoothstep
// interpolation): the blotches of the skin texture at one scale.
class ValueNoise {
 public:
  ValueNoise(int cells, core::Rng& rng) : cells_(cells), values_((cells + 1) * (cells + 1)) {
    for (double& v : values_) v = 2 * core::UniformUnit(rng) - 1;
  }
  // (x, y) in [0, 1]².
  double At(double x, double y) const {
    const double fx = x * cells_, fy = y * cells_;
    const int ix = std::min(static_cast<int>(fx), cells_ - 1);
    const int iy = std::min(static_cast<int>(fy), cells_ - 1);
    const double tx = Smooth(fx - ix), ty = Smooth(fy - iy);
    auto v = [&](int i, int j) { return values_[j * (cells_ + 1) + i]; };
    return (1 - ty) * ((1 - tx) * v(ix, iy) + tx * v(ix + 1, iy)) +
           ty * ((1 - tx) * v(ix, iy + 1) + tx * v(ix + 1, iy + 1));
  }

 private:
  static double Smooth(double t) { return t * t * (3 - 2 * t); }
  int cells_;
  std::vector<double> values_;
};

std::uint8_t ToByte(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(255 * v), 0L, 255L));
}

// The skin texture, a multiplier of the material colours (near 1): large faint blotches that
// redden the skin a little, medium mottling, fine grain and sparse dark pores.
core::Image SkinTexture(int size, std::uint64_t seed) {
  core::Rng rng(seed);
  const ValueNoise blotches(12, rng), mottle(40, rng), grain(160, rng);
  core::Image texture(size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const double u = (x + 0.5) / size, v = (y + 0.5) / size;
      const double b = blotches.At(u, v), m = mottle.At(u, v), g = grain.At(u, v);
      double level = 0.93 + 0.025 * m + 0.015 * g;
      if (core::UniformUnit(rng) < 0.012) level -= 0.08;  // a pore
      const double red = 0.03 * std::max(b, 0.0);         // blotches redden ...
      const double pale = 0.02 * std::max(-b, 0.0);       // ... or pale the skin
      texture.at(x, y) = {ToByte(level + red + pale), ToByte(level - red + pale),
                          ToByte(level - 0.6 * red + 1.3 * pale)};
    }
  }
  return texture;
}

// Standard normal quantiles Φ⁻¹((k + 0.5) / 65536), k = 0 … 65535 (bisection on
// Φ(x) = erfc(−x / √2) / 2): a 16-bit uniform index gives a normal deviate, so one 64-bit draw
// of the generator gives four. Its variance is 1 − 2e-4 (tails beyond ±4.3σ are cut).
const std::vector<float>& NormalQuantiles() {
  static const std::vector<float> table = [] {
    std::vector<float> t(65536);
    for (int k = 0; k < 65536; ++k) {
      const double p = (k + 0.5) / 65536;
      double lo = -10, hi = 10;
      for (int i = 0; i < 48; ++i) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
      }
      t[k] = static_cast<float>(0.5 * (lo + hi));
    }
    return t;
  }();
  return table;
}

// Box filter by an integer factor.
core::Image Downsample(const core::Image& image, int factor) {
  if (factor == 1) return image;
  core::Image out(image.width / factor, image.height / factor);
  const int n = factor * factor;
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      int r = 0, g = 0, b = 0;
      for (int j = 0; j < factor; ++j) {
        for (int i = 0; i < factor; ++i) {
          const core::Rgb& p = image.at(factor * x + i, factor * y + j);
          r += p.r;
          g += p.g;
          b += p.b;
        }
      }
      out.at(x, y) = {static_cast<std::uint8_t>((r + n / 2) / n),
                      static_cast<std::uint8_t>((g + n / 2) / n),
                      static_cast<std::uint8_t>((b + n / 2) / n)};
    }
  }
  return out;
}

}  // namespace

stimuli::Lighting NaturalOptions::DefaultLighting() {
  stimuli::Lighting l;
  l.key_direction = Eigen::Vector3d(-0.45, 0.55, 0.75);
  l.key_intensity = 0.72;
  l.fill_direction = Eigen::Vector3d(0.7, 0.05, 0.7);
  l.fill_intensity = 0.3;
  l.ambient = 0.2;
  l.specular = 0.1;
  l.shininess = 20;
  l.background = {74, 82, 92};
  return l;
}

void NaturalOptions::Check() const {
  auto fail = [](const std::string& field, double value, const std::string& expected) {
    throw core::InputError("natural video option " + field + " = " + std::to_string(value) +
                           ": expected " + expected);
  };
  if (!(camera_noise >= 0 && camera_noise <= 50)) fail("camera_noise", camera_noise, "0 to 50");
  if (supersample < 1 || supersample > 4) fail("supersample", supersample, "1 to 4");
  if (texture_size < 16 || texture_size > 4096) {
    fail("texture_size", texture_size, "16 to 4096 texels");
  }
  if (!(bead_radius_mm > 0 && bead_radius_mm <= 10)) {
    fail("bead_radius_mm", bead_radius_mm, "more than 0 and at most 10 mm");
  }
}

stimuli::View PresentationView() { return stimuli::View{}; }

stimuli::View TeleconferenceView() {
  stimuli::View v;
  v.px_per_mm = 3.0;
  v.centre = Eigen::Vector3d(0, 22, 10);  // 128 × 192 mm: from above the brows to below the chin
  return v;
}

Eigen::Vector3f MaterialColour(Material material) {
  switch (material) {
    case Material::kSkin:
      return {0.86f, 0.66f, 0.55f};
    case Material::kLip:
      return {0.70f, 0.30f, 0.31f};
    case Material::kMouth:
      return {0.16f, 0.04f, 0.05f};
    case Material::kTeeth:
      return {0.92f, 0.89f, 0.80f};
    case Material::kSclera:
      return {0.92f, 0.91f, 0.88f};
    case Material::kIris:
      return {0.30f, 0.21f, 0.13f};
    case Material::kPupil:
      return {0.03f, 0.03f, 0.03f};
    case Material::kNostril:
      return {0.28f, 0.13f, 0.11f};
    case Material::kBrow:  // darker than the hair: a brow's border vertices blend with skin
      return {0.12f, 0.08f, 0.05f};
    case Material::kHair:
      return {0.19f, 0.12f, 0.08f};
  }
  return {1, 1, 1};
}

NaturalFilm::NaturalFilm(const VirtualSpeaker& speaker, NaturalOptions options)
    : speaker_(&speaker), options_(std::move(options)) {
  options_.Check();
  view_ = options_.view.value_or(
      options_.look == NaturalOptions::Look::kBeads ? PresentationView() : TeleconferenceView());
  texture_ = SkinTexture(options_.texture_size, options_.seed);
  const Mesh& rest = speaker.rest_mesh();
  // Planar texture coordinates from the rest mesh's front projection.
  const Eigen::Vector3d lo = rest.vertices.rowwise().minCoeff();
  const Eigen::Vector3d hi = rest.vertices.rowwise().maxCoeff();
  // One vertex per (original vertex, material) pair, except that skin, hair, brows and
  // nostrils share their vertices: lips, teeth, mouth and eyes get crisp borders, while hair
  // and brows fade into the skin over one ring of triangles (their borders follow the mesh's
  // triangles, and a hard edge there shows the staircase).
  auto soft = [](Material m) {
    return m == Material::kSkin || m == Material::kHair || m == Material::kBrow ||
           m == Material::kNostril;
  };
  std::map<std::pair<int, Material>, int> index;
  std::vector<Eigen::Vector3f> colour_sum;
  std::vector<int> colour_count;
  mesh_.triangles.reserve(rest.triangles.size());
  for (std::size_t t = 0; t < rest.triangles.size(); ++t) {
    const Material m = rest.materials.empty() ? Material::kSkin : rest.materials[t];
    const Material key = soft(m) ? Material::kSkin : m;
    std::array<int, 3> tri;
    for (int k = 0; k < 3; ++k) {
      auto [it, inserted] =
          index.try_emplace({rest.triangles[t][k], key}, static_cast<int>(source_.size()));
      if (inserted) {
        source_.push_back(rest.triangles[t][k]);
        colour_sum.push_back(Eigen::Vector3f::Zero());
        colour_count.push_back(0);
      }
      tri[k] = it->second;
      colour_sum[it->second] += MaterialColour(m);
      ++colour_count[it->second];
    }
    mesh_.triangles.push_back(tri);
    // The teeth and the mouth interior are seen from both sides through the open mouth: with
    // back faces culled (mesh_.closed) they are drawn twice, once per winding.
    if (m == Material::kTeeth || m == Material::kMouth)
      mesh_.triangles.push_back({tri[0], tri[2], tri[1]});
  }
  const auto n = static_cast<Eigen::Index>(source_.size());
  mesh_.colours.resize(3, n);
  mesh_.uv.resize(2, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = rest.vertices.col(source_[i]);
    mesh_.colours.col(i) = colour_sum[i] / static_cast<float>(colour_count[i]);
    mesh_.uv.col(i) << static_cast<float>((p.x() - lo.x()) / (hi.x() - lo.x())),
        static_cast<float>((hi.y() - p.y()) / (hi.y() - lo.y()));
  }
  mesh_.texture = &texture_;
  mesh_.closed = true;  // the head is closed and outward-oriented (teeth, mouth: both windings)
  for (std::size_t i = 0; i < speaker.points().size(); ++i) {
    if (speaker.points()[i].InGroup(tracker::groups::kBead)) {
      bead_indices_.push_back(static_cast<int>(i));
    }
  }
  stimuli::View render_view = view_;
  render_view.width *= options_.supersample;
  render_view.height *= options_.supersample;
  render_view.px_per_mm *= options_.supersample;
  renderer_ = std::make_unique<stimuli::Renderer>(render_view);
}

NaturalFilm::~NaturalFilm() = default;
NaturalFilm::NaturalFilm(NaturalFilm&&) noexcept = default;
NaturalFilm& NaturalFilm::operator=(NaturalFilm&&) noexcept = default;

std::vector<stimuli::Bead> NaturalFilm::VisibleBeads(const Posture& posture) const {
  std::vector<stimuli::Bead> beads;
  if (options_.look != NaturalOptions::Look::kBeads) return beads;
  const Eigen::Vector3d camera = stimuli::ViewCameraPosition(view_);
  for (int i : bead_indices_) {
    const Eigen::Vector3d p = posture.points.col(i);
    if (posture.normals.col(i).dot(camera - p) <= 0) continue;
    beads.push_back({p, options_.bead_radius_mm, options_.bead_colour});
  }
  return beads;
}

core::Image NaturalFilm::Frame(const Posture& posture, int frame_index) {
  const Mesh& rest = speaker_->rest_mesh();
  if (posture.mesh.vertices.cols() != rest.vertices.cols() ||
      posture.mesh.triangles.size() != rest.triangles.size() ||
      posture.points.cols() != static_cast<Eigen::Index>(speaker_->points().size())) {
    throw core::InputError("natural video: the posture has " +
                           std::to_string(posture.mesh.vertices.cols()) + " mesh vertices and " +
                           std::to_string(posture.points.cols()) + " points, expected " +
                           std::to_string(rest.vertices.cols()) + " and " +
                           std::to_string(speaker_->points().size()) + " (this speaker's)");
  }
  const Eigen::Matrix3Xf vertices = posture.mesh.vertices.cast<float>();
  const Eigen::Matrix3Xf normals = stimuli::VertexNormals(vertices, posture.mesh.triangles);
  const auto n = static_cast<Eigen::Index>(source_.size());
  mesh_.vertices.resize(3, n);
  mesh_.normals.resize(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    mesh_.vertices.col(i) = vertices.col(source_[i]);
    mesh_.normals.col(i) = normals.col(source_[i]);
  }
  return Develop(renderer_->Textured(mesh_, options_.lighting, VisibleBeads(posture)), frame_index);
}

core::Image NaturalFilm::Shoot(const stimuli::RenderMesh& mesh,
                               const std::vector<stimuli::Bead>& beads, int frame_index) {
  return Develop(renderer_->Textured(mesh, options_.lighting, beads), frame_index);
}

core::Image NaturalFilm::Develop(const core::Image& rendered, int frame_index) {
  core::Image image = Downsample(rendered, options_.supersample);
  if (options_.camera_noise > 0) {
    // The frame's own stream: (seed, frame index) → a distinct mt19937_64 seed.
    core::Rng rng(options_.seed ^
                  (0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(frame_index) + 1)));
    if (noise_offsets_.empty()) {
      const std::vector<float>& quantiles = NormalQuantiles();
      const auto sigma = static_cast<float>(options_.camera_noise);
      noise_offsets_.resize(quantiles.size());
      for (std::size_t k = 0; k < quantiles.size(); ++k)
        noise_offsets_[k] = static_cast<std::int16_t>(std::lround(sigma * quantiles[k]));
    }
    std::uint64_t bits = 0;
    int left = 0;  // 16-bit indices left in `bits`
    auto noisy = [&](std::uint8_t v) {
      if (left == 0) {
        bits = rng();
        left = 4;
      }
      const int x = v + noise_offsets_[bits & 0xFFFF];
      bits >>= 16;
      --left;
      return static_cast<std::uint8_t>(std::clamp(x, 0, 255));
    };
    for (core::Rgb& p : image.pixels) p = {noisy(p.r), noisy(p.g), noisy(p.b)};
  }
  return image;
}

stimuli::RenderMesh PostureRenderMesh(const Posture& posture) {
  stimuli::RenderMesh mesh;
  mesh.vertices = posture.mesh.vertices.cast<float>();
  mesh.triangles = posture.mesh.triangles;
  return mesh;
}

core::Image WorldPointLight(stimuli::Renderer& renderer, const VirtualSpeaker& speaker,
                            const Posture& posture, const stimuli::PointLightOptions& options) {
  return renderer.PointLight(PostureRenderMesh(posture),
                             stimuli::SelectPointLightPoints(speaker.points(), posture.points,
                                                             posture.normals, options.layout),
                             options);
}

}  // namespace plavis::speaker
