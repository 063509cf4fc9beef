#include "tracker/track/texture_residual.h"

#include <algorithm>
#include <cstring>

#include "core/error.h"

namespace plavis::tracker {

namespace {

// The loops below are compiled three times, for AVX-512, AVX2 and the baseline (SSE2), and
// the processor's best is chosen when the program loads (GCC's and Clang's function
// multi-versioning). Every value is the same in the three: they are element-wise IEEE
// operations in the same order (no reduction is vectorised; the file is compiled with
// -ffp-contract=off, so no fused multiply-add either).
#define PLAVIS_TEXTURE_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))

constexpr int kBlock = TextureResidual::kBlockTexels;

/// Byte offsets of the nearest pixels of `count` texels and their weights (1 when in the
/// support and modelled): SampleTexture's test, written as arithmetic on masks so that it
/// vectorises. A texel outside has offset 0 and weight 0; its coordinates are clamped first
/// (NaN included) so that every conversion to int is defined.
PLAVIS_TEXTURE_CLONES void NearestOffsets(const float* __restrict u, const float* __restrict v,
                                          const float* __restrict z, const float* __restrict valid,
                                          int count, int width, int height, int step,
                                          std::int32_t* __restrict offset,
                                          float* __restrict weight) {
  const float u_end = width - 0.5f, v_end = height - 0.5f;
  for (int x = 0; x < count; ++x) {
    const float uu = u[x], vv = v[x];
    const int inside = (z[x] > 0) & (uu >= -0.5f) & (uu < u_end) & (vv >= -0.5f) & (vv < v_end);
    float uc = uu >= -0.5f ? uu : -0.5f, vc = vv >= -0.5f ? vv : -0.5f;
    uc = uc < u_end ? uc : u_end, vc = vc < v_end ? vc : v_end;
    // u + 0.5 ≥ 0 here: truncation is the floor (as SampleTexture).
    const int col = static_cast<int>(uc + 0.5f), row = static_cast<int>(vc + 0.5f);
    offset[x] = (row * step + 3 * col) * inside;
    weight[x] = valid[x] * static_cast<float>(inside);
  }
}

/// The 4 bytes from each offset (B, G, R of the pixel, then a byte of the next one or of the
/// padding): one load per texel. `pixels` has 3 bytes of padding after its last pixel.
PLAVIS_TEXTURE_CLONES void GatherWords(const std::uint8_t* __restrict pixels,
                                       const std::int32_t* __restrict offset, int count,
                                       std::uint32_t* __restrict word) {
  for (int x = 0; x < count; ++x) std::memcpy(&word[x], pixels + offset[x], 4);
}

/// I_a at the nearest pixels: R, G, B from the little-endian words B | G << 8 | R << 16.
PLAVIS_TEXTURE_CLONES void UnpackWords(const std::uint32_t* __restrict word, int count,
                                       float* __restrict r, float* __restrict g,
                                       float* __restrict b) {
  for (int x = 0; x < count; ++x) {
    r[x] = static_cast<float>(static_cast<std::int32_t>((word[x] >> 16) & 0xff));
    g[x] = static_cast<float>(static_cast<std::int32_t>((word[x] >> 8) & 0xff));
    b[x] = static_cast<float>(static_cast<std::int32_t>(word[x] & 0xff));
  }
}

/// The four pixels of `count` texels' bilinear interpolation (SampleTexture's formula: border
/// pixels repeated half a pixel out) and the support, as arithmetic on masks so that it
/// vectorises: `weight` as NearestOffsets; `offset` the byte offsets in the rows of
/// `row_bytes` of the pixels (u0, v0), (u0 + 1, v0), (u0, v0 + 1), (u0 + 1, v0 + 1), the step
/// 0 at the last column or row; `corner` their weights w00, w01, w10, w11, the same float
/// expressions in the same order as the scalar loop this replaced. Every texel's coordinates
/// are clamped to [0, w − 1] × [0, h − 1] (NaN to 0), so every offset is a pixel of the image.
PLAVIS_TEXTURE_CLONES void BilinearOffsets(const float* __restrict u, const float* __restrict v,
                                           const float* __restrict z, const float* __restrict valid,
                                           int count, int width, int height, int row_bytes,
                                           std::int32_t (*__restrict offset)[kBlock],
                                           float (*__restrict corner)[kBlock],
                                           float* __restrict weight) {
  const float u_end = width - 0.5f, v_end = height - 0.5f;
  const float u_max = static_cast<float>(width - 1), v_max = static_cast<float>(height - 1);
  for (int x = 0; x < count; ++x) {
    const float uu = u[x], vv = v[x];
    const int inside = (z[x] > 0) & (uu >= -0.5f) & (uu < u_end) & (vv >= -0.5f) & (vv < v_end);
    weight[x] = valid[x] * static_cast<float>(inside);
    // std::min(std::max(uu, 0.f), u_max) (std::max(a, b) is a < b ? b : a, std::min(a, b)
    // b < a ? b : a) for every uu but NaN, which becomes 0 instead of staying NaN.
    const float um = uu >= 0.f ? uu : 0.f, vm = vv >= 0.f ? vv : 0.f;
    const float uc = u_max < um ? u_max : um, vc = v_max < vm ? v_max : vm;
    const int u0 = static_cast<int>(uc), v0 = static_cast<int>(vc);
    const int du = u0 + 1 < width ? 3 : 0;
    const int dv = v0 + 1 < height ? row_bytes : 0;
    const float au = uc - u0, av = vc - v0;
    corner[0][x] = (1 - au) * (1 - av);
    corner[1][x] = au * (1 - av);
    corner[2][x] = (1 - au) * av;
    corner[3][x] = au * av;
    const int p = v0 * row_bytes + 3 * u0;
    offset[0][x] = p;
    offset[1][x] = p + du;
    offset[2][x] = p + dv;
    offset[3][x] = p + dv + du;
  }
}

/// I_a from the four pixels at `offset`, weighted by `corner`: per channel w00 p00 + w01 p01 +
/// w10 p10 + w11 p11 in that order (uint8 to float, exact), 0 where weight = 0. One 4-byte
/// word per pixel (`pixels` has 3 bytes of padding after its last pixel).
PLAVIS_TEXTURE_CLONES void GatherBilinear(const std::uint8_t* __restrict pixels,
                                          const std::int32_t (*__restrict offset)[kBlock],
                                          const float (*__restrict corner)[kBlock],
                                          const float* __restrict weight, int count,
                                          float* __restrict r, float* __restrict g,
                                          float* __restrict b) {
  for (int x = 0; x < count; ++x) {
    std::uint32_t word[4];
    for (int k = 0; k < 4; ++k) std::memcpy(&word[k], pixels + offset[k][x], 4);
    const auto channel = [&](int shift) {
      const auto byte = [&](int k) {
        return static_cast<float>(static_cast<std::int32_t>((word[k] >> shift) & 0xff));
      };
      const float sum = corner[0][x] * byte(0) + corner[1][x] * byte(1) + corner[2][x] * byte(2) +
                        corner[3][x] * byte(3);
      return weight[x] == 0 ? 0.f : sum;
    };
    r[x] = channel(16), g[x] = channel(8), b[x] = channel(0);
  }
}

/// T(α) = T0 + M_T α on one block, mode after mode (eq. 2.2; TextureModel::Predict's order:
/// T0 + a0 m0 rounds as T0 copied, then a0 m0 added). `rows` is one block of the packed
/// model (valid, T0 R G B, then M_T R G B per mode; `stride` floats each).
PLAVIS_TEXTURE_CLONES void PredictTexels(const float* __restrict rows, int stride,
                                         const float* __restrict alpha, int modes, int count,
                                         float* __restrict sr, float* __restrict sg,
                                         float* __restrict sb) {
  const float* t0r = rows + stride;
  const float* t0g = t0r + stride;
  const float* t0b = t0g + stride;
  if (modes == 0) {
    std::copy_n(t0r, count, sr), std::copy_n(t0g, count, sg), std::copy_n(t0b, count, sb);
    return;
  }
  const float* mr = rows + 4 * stride;
  for (int x = 0; x < count; ++x) {
    sr[x] = t0r[x] + alpha[0] * mr[x];
    sg[x] = t0g[x] + alpha[0] * mr[stride + x];
    sb[x] = t0b[x] + alpha[0] * mr[2 * stride + x];
  }
  for (int k = 1; k < modes; ++k) {
    const float a = alpha[k];
    mr = rows + (4 + 3 * k) * stride;
    for (int x = 0; x < count; ++x) {
      sr[x] += a * mr[x];
      sg[x] += a * mr[stride + x];
      sb[x] += a * mr[2 * stride + x];
    }
  }
}

/// ‖e_t‖² weighted, e = I_a / L_a − T / L_s per channel on the non-black texels (RGB / L,
/// L = (R + G + B) / 3; eq. 3.4): the residual loop's expression, term for term. The divisor
/// is chosen before dividing so that the loop has no branch. Returns the texels of weight 1.
PLAVIS_TEXTURE_CLONES std::int32_t SquaresOfTexels(
    const float* __restrict r, const float* __restrict g, const float* __restrict b,
    const float* __restrict sr, const float* __restrict sg, const float* __restrict sb,
    const float* __restrict weight, int count, float* __restrict square) {
  std::int32_t texels = 0;
  for (int x = 0; x < count; ++x) {
    const float la = r[x] + g[x] + b[x];
    const float ls = sr[x] + sg[x] + sb[x];
    const float qa = 3.0f / (la > 0 ? la : 1.0f);
    const float qs = 3.0f / (ls > 0 ? ls : 1.0f);
    const float ka = la > 0 ? qa : 0.0f;
    const float ks = ls > 0 ? qs : 0.0f;
    const float e0 = r[x] * ka - sr[x] * ks;
    const float e1 = g[x] * ka - sg[x] * ks;
    const float e2 = b[x] * ka - sb[x] * ks;
    square[x] = weight[x] * (e0 * e0 + e1 * e1 + e2 * e2);
    texels += weight[x] > 0;
  }
  return texels;
}

/// TextureNormalisation::kFace's first pass on one block: Σ w (R + G + B) of I_a and of T(α)
/// into `la`, `ls`, in kLanes partial sums (texel x into lane x mod kLanes, so that the loop
/// vectorises with the same order in every clone) added lane by lane at the end. Returns the
/// texels of weight 1.
PLAVIS_TEXTURE_CLONES std::int32_t SumIntensities(
    const float* __restrict r, const float* __restrict g, const float* __restrict b,
    const float* __restrict sr, const float* __restrict sg, const float* __restrict sb,
    const float* __restrict weight, int count, float* la, float* ls) {
  constexpr int kLanes = 16;
  float lane_a[kLanes] = {}, lane_s[kLanes] = {};
  std::int32_t texels = 0;
  int x = 0;
  for (; x + kLanes <= count; x += kLanes) {
    for (int j = 0; j < kLanes; ++j) {
      const float w = weight[x + j];
      lane_a[j] += w * (r[x + j] + g[x + j] + b[x + j]);
      lane_s[j] += w * (sr[x + j] + sg[x + j] + sb[x + j]);
      texels += w > 0;
    }
  }
  for (int j = 0; x < count; ++x, ++j) {
    const float w = weight[x];
    lane_a[j] += w * (r[x] + g[x] + b[x]);
    lane_s[j] += w * (sr[x] + sg[x] + sb[x]);
    texels += w > 0;
  }
  float a = 0, s = 0;
  for (int j = 0; j < kLanes; ++j) a += lane_a[j], s += lane_s[j];
  *la = a, *ls = s;
  return texels;
}

/// TextureNormalisation::kFace's squares: ‖e_t‖² weighted, e = I_a ka − T ks per channel, ka
/// and ks the reciprocals of the support's mean intensities L̄_a and L̄_s (eq. 3.4 with one L).
PLAVIS_TEXTURE_CLONES void ScaledSquaresOfTexels(
    const float* __restrict r, const float* __restrict g, const float* __restrict b,
    const float* __restrict sr, const float* __restrict sg, const float* __restrict sb,
    const float* __restrict weight, int count, float ka, float ks, float* __restrict square) {
  for (int x = 0; x < count; ++x) {
    const float e0 = r[x] * ka - sr[x] * ks;
    const float e1 = g[x] * ka - sg[x] * ks;
    const float e2 = b[x] * ka - sb[x] * ks;
    square[x] = weight[x] * (e0 * e0 + e1 * e1 + e2 * e2);
  }
}

/// Adds a block's squares (texels begin … begin + count of `total`) in texel order to `run`,
/// and `run` to `squared` at the end of every kSumTexels texels and of the last block: the float
/// runs added in double of the residual loop TextureResidual replaced.
void AddSquares(const float* square, int begin, int count, int total, float* run, double* squared) {
  for (int x = 0; x < count; ++x) *run += square[x];
  if ((begin + count) % TextureResidual::kSumTexels == 0 || begin + count == total) {
    *squared += *run;
    *run = 0;
  }
}

}  // namespace

const char* TextureNormalisationName(TextureNormalisation normalisation) {
  return normalisation == TextureNormalisation::kFace ? "face" : "texel";
}

TextureNormalisation ParseTextureNormalisation(const std::string& name, const std::string& what) {
  if (name == "texel") return TextureNormalisation::kTexel;
  if (name == "face") return TextureNormalisation::kFace;
  throw core::InputError(what + ": '" + name + "', expected texel or face");
}

TextureResidual::TextureResidual(const TextureModel& model, TextureSampling sampling,
                                 TextureNormalisation normalisation)
    : sampling_(sampling),
      normalisation_(normalisation),
      texel_count_(model.space.texel_count()),
      modes_(static_cast<int>(model.mt.cols())),
      row_floats_((4 + 3 * modes_) * kBlockTexels),
      coefficients_(modes_) {
  if (model.t0.size() != 3 * static_cast<Eigen::Index>(texel_count_) ||
      (modes_ > 0 && model.mt.rows() != model.t0.size()) ||
      model.valid.size() != static_cast<std::size_t>(texel_count_)) {
    throw core::InputError("texture model: T0, M_T and the valid texels disagree in size");
  }
  const int blocks = (texel_count_ + kBlockTexels - 1) / kBlockTexels;
  rows_.assign(static_cast<std::size_t>(blocks) * row_floats_, 0.f);
  if (normalisation_ == TextureNormalisation::kFace) {
    const std::size_t n = static_cast<std::size_t>(blocks) * kBlockTexels;
    for (std::vector<float>* a :
         {&face_.r, &face_.g, &face_.b, &face_.sr, &face_.sg, &face_.sb, &face_.weight})
      a->assign(n, 0.f);
  }
  for (int t = 0; t < texel_count_; ++t) {
    float* rows = rows_.data() + static_cast<std::size_t>(t / kBlockTexels) * row_floats_;
    const int x = t % kBlockTexels;
    rows[x] = model.valid[t] ? 1.f : 0.f;
    for (int c = 0; c < 3; ++c) {
      const Eigen::Index i = 3 * static_cast<Eigen::Index>(t) + c;
      rows[(1 + c) * kBlockTexels + x] = model.t0(i);
      for (int k = 0; k < modes_; ++k) rows[(4 + 3 * k + c) * kBlockTexels + x] = model.mt(i, k);
    }
  }
}

void TextureResidual::SetImage(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw core::InputError("texture cost: expected an 8-bit 3-channel (BGR) image");
  width_ = bgr.cols, height_ = bgr.rows;
  const std::size_t row_bytes = 3 * static_cast<std::size_t>(width_);
  pixels_.resize(row_bytes * height_ + 3);  // the padding read by the last pixel's word
  for (int y = 0; y < height_; ++y) std::memcpy(&pixels_[y * row_bytes], bgr.ptr(y), row_bytes);
}

void TextureResidual::ReadBlock(const float* u, const float* v, const float* z, int count,
                                const float* valid, float* r, float* g, float* b, float* weight) {
  const int row_bytes = 3 * width_;
  if (sampling_ == TextureSampling::kNearest) {
    NearestOffsets(u, v, z, valid, count, width_, height_, row_bytes, block_.offset, weight);
    GatherWords(pixels_.data(), block_.offset, count, block_.word);
    UnpackWords(block_.word, count, r, g, b);
    return;
  }
  BilinearOffsets(u, v, z, valid, count, width_, height_, row_bytes, block_.corner_offset,
                  block_.corner_weight, weight);
  GatherBilinear(pixels_.data(), block_.corner_offset, block_.corner_weight, weight, count, r, g,
                 b);
}

TextureResidual::Sum TextureResidual::Accumulate(const TextureSampler& projected,
                                                 const double* alpha) {
  return Accumulate(projected.u(), projected.v(), projected.z(), alpha);
}

TextureResidual::Sum TextureResidual::Accumulate(const float* u, const float* v, const float* z,
                                                 const double* alpha) {
  if (pixels_.empty()) throw core::Error("TextureResidual: no image set");
  for (int k = 0; k < modes_; ++k) coefficients_[k] = static_cast<float>(alpha[k]);
  if (normalisation_ == TextureNormalisation::kFace) return AccumulateFace(u, v, z);
  Sum sum;
  float run = 0;  // the squares of the current kSumTexels texels, in texel order
  for (int begin = 0; begin < texel_count_; begin += kBlockTexels) {
    const int count = std::min(kBlockTexels, texel_count_ - begin);
    const float* rows = rows_.data() + static_cast<std::size_t>(begin / kBlockTexels) * row_floats_;
    ReadBlock(u + begin, v + begin, z + begin, count, rows, block_.r, block_.g, block_.b,
              block_.weight);
    PredictTexels(rows, kBlockTexels, coefficients_.data(), modes_, count, block_.sr, block_.sg,
                  block_.sb);
    sum.texels += SquaresOfTexels(block_.r, block_.g, block_.b, block_.sr, block_.sg, block_.sb,
                                  block_.weight, count, block_.square);
    AddSquares(block_.square, begin, count, texel_count_, &run, &sum.squared);
  }
  return sum;
}

TextureResidual::Sum TextureResidual::AccumulateFace(const float* u, const float* v,
                                                     const float* z) {
  // Pass 1: I_a, T(α) and the support of every block, kept; their intensities over the support
  // added (in float within a block, SumIntensities's order; the blocks in double).
  Sum sum;
  double intensity_a = 0, intensity_s = 0;
  for (int begin = 0; begin < texel_count_; begin += kBlockTexels) {
    const int count = std::min(kBlockTexels, texel_count_ - begin);
    const float* rows = rows_.data() + static_cast<std::size_t>(begin / kBlockTexels) * row_floats_;
    float* r = &face_.r[begin];
    float* g = &face_.g[begin];
    float* b = &face_.b[begin];
    float* sr = &face_.sr[begin];
    float* sg = &face_.sg[begin];
    float* sb = &face_.sb[begin];
    float* weight = &face_.weight[begin];
    ReadBlock(u + begin, v + begin, z + begin, count, rows, r, g, b, weight);
    PredictTexels(rows, kBlockTexels, coefficients_.data(), modes_, count, sr, sg, sb);
    float la = 0, ls = 0;
    sum.texels += SumIntensities(r, g, b, sr, sg, sb, weight, count, &la, &ls);
    intensity_a += la, intensity_s += ls;
  }
  if (sum.texels == 0) return sum;
  // Pass 2: e = I_a / L̄_a − T / L̄_s, L̄ = Σ (R + G + B) / (3 n); a black mean reads as 0 (as a
  // black texel does with kTexel).
  const double n3 = 3.0 * static_cast<double>(sum.texels);
  const float ka = intensity_a > 0 ? static_cast<float>(n3 / intensity_a) : 0.f;
  const float ks = intensity_s > 0 ? static_cast<float>(n3 / intensity_s) : 0.f;
  float run = 0;
  for (int begin = 0; begin < texel_count_; begin += kBlockTexels) {
    const int count = std::min(kBlockTexels, texel_count_ - begin);
    ScaledSquaresOfTexels(&face_.r[begin], &face_.g[begin], &face_.b[begin], &face_.sr[begin],
                          &face_.sg[begin], &face_.sb[begin], &face_.weight[begin], count, ka, ks,
                          block_.square);
    AddSquares(block_.square, begin, count, texel_count_, &run, &sum.squared);
  }
  return sum;
}

}  // namespace plavis::tracker
