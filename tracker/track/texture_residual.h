#pragma once
// The texture residual of the tracker's cost (thesis eq. 3.1-3.4), summed: the
// analysed image read at every texel of the projected posture, the model's texture T(α) =
// T0 + M_T α, both intensity-normalised per texel (non-black: RGB / L, L = (R + G + B) / 3),
// their squared difference summed over the texels of the support S(p) that the model holds;
// or, not in the thesis (TextureNormalisation::kFace), both normalised by one mean intensity
// over the support, read in a first pass over the blocks.
//
// Why not the algebraic shortcut (‖a − T0 − M_T α‖² expanded into Σa², a·T0, M_Tᵀa and terms
// in α alone, precomputed once per model): the thesis normalises each pixel by its own
// intensity ("pour les pixels non-noirs les valeurs RGB sont divisées par L", section 3.2.1),
// so the residual of texel t is a_t / L_a,t − T_t(α) / L_s,t, and L_s,t = 1ᵀ T_t(α) depends on
// α texel by texel: no sum over the texels factors out of α, and T(α) must be formed per
// evaluation. What this class does instead is the same arithmetic in the same order as
// TextureSampler::SampleTexture, TextureModel::Predict and the residual loop it replaced (so
// the tracks are byte-identical), laid out so that the compiler vectorises it: the model's
// T0 and M_T repacked once, per block of kBlockTexels texels, channel by channel (structure
// of arrays); per evaluation and block, in cache: the pixel offsets and the support (one
// vectorised loop; bilinear: the four pixels' offsets and weights), the gather of the pixels
// (one 4-byte word each), their colours (bilinear: weighted in the scalar formula's order),
// T(α), the squares of the normalised differences (all vectorised), then the squares added
// in texel order.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tracker/appearance/appearance_model.h"
#include "tracker/appearance/texture_space.h"

namespace plavis::tracker {

/// How the analysed image and the model's texture are intensity-normalised before their
/// difference (docs/TRACKING.md, "The texture's normalisation").
enum class TextureNormalisation {
  /// Each texel by its own L = (R + G + B) / 3 (the thesis, section 3.2.1): only the colour's
  /// chromaticity is left, the shading of the face is divided out.
  kTexel,
  /// Every texel by one L, the mean of L over the texels of the support (not in the thesis):
  /// invariant to a global gain as the thesis's, but the shading is kept — on a bead-free face
  /// what shows the lower lip's protrusion and the head's distance.
  kFace,
};
/// "texel" / "face"; ParseTextureNormalisation throws InputError naming `what` otherwise.
const char* TextureNormalisationName(TextureNormalisation normalisation);
TextureNormalisation ParseTextureNormalisation(const std::string& name, const std::string& what);

class TextureResidual {
 public:
  /// Texels per block: the block's scratch (about 11 KB) and model rows stay in L1/L2 cache.
  static constexpr int kBlockTexels = 256;
  /// The squares are added in float within runs of this many texels (by texel index), the
  /// runs in double: the order of the residual loop this replaced (frame_cost.cc before).
  static constexpr int kSumTexels = 1024;

  /// Repacks `model`'s T0, M_T and valid texels (kept by value: the model may go). `sampling`
  /// is how the image is read at a texel's projection, `normalisation` how both textures are
  /// intensity-normalised.
  TextureResidual(const TextureModel& model, TextureSampling sampling,
                  TextureNormalisation normalisation = TextureNormalisation::kTexel);

  struct Sum {
    /// Σ over the texels of ‖e_t‖² (eq. 3.4, normalised colours). kFace: e_t = I_a,t / L̄_a −
    /// T_t(α) / L̄_s, L̄ the mean of L over the texels of the support (a black texel included).
    double squared = 0;
    std::int64_t texels = 0;  ///< texels of the support that the model holds (N_e = 3 texels)
  };

  /// The analysed frame (CV_8UC3, OpenCV's BGR order), copied once with 3 bytes of padding
  /// (so that a pixel is read as one 4-byte word, by either sampling). Throws InputError for
  /// another type.
  void SetImage(const cv::Mat& bgr);

  /// The sum for the texels' projections in `projected` (TextureSampler::ProjectTexels of the
  /// same texture space, just called) over the image set, at the parameters `alpha` (one per
  /// M_T column; ignored by tex_cst). Allocates nothing.
  Sum Accumulate(const TextureSampler& projected, const double* alpha);
  /// The same for texel t projected at (u[t], v[t]) of depth sign z[t] (texel_count each; any
  /// float, NaN included: a texel outside the image or with z ≤ 0 is out of the support).
  Sum Accumulate(const float* u, const float* v, const float* z, const double* alpha);

 private:
  /// Per-block scratch, one structure of arrays (about 18 KB: in L1 cache).
  struct Block {
    alignas(64) std::int32_t offset[kBlockTexels];  // byte offset of the nearest pixel
    alignas(64) std::uint32_t word[kBlockTexels];   // its B, G, R bytes (and one more)
    alignas(64) float weight[kBlockTexels];         // 1 in the support and modelled, else 0
    alignas(64) float r[kBlockTexels], g[kBlockTexels], b[kBlockTexels];     // I_a
    alignas(64) float sr[kBlockTexels], sg[kBlockTexels], sb[kBlockTexels];  // T(α)
    alignas(64) float square[kBlockTexels];  // ‖e_t‖², weighted
    // Bilinear: the four pixels (u0, v0), (u0 + 1, v0), (u0, v0 + 1), (u0 + 1, v0 + 1).
    alignas(64) std::int32_t corner_offset[4][kBlockTexels];  // their byte offsets
    alignas(64) float corner_weight[4][kBlockTexels];         // w00, w01, w10, w11
  };
  /// I_a and the support of `count` texels (the block's u, v, z) into r, g, b and weight (count
  /// each: block_'s, or the face's arrays); the offsets' scratch is block_'s.
  void ReadBlock(const float* u, const float* v, const float* z, int count, const float* valid,
                 float* r, float* g, float* b, float* weight);
  /// Accumulate with kFace: a first pass reads every block's I_a and T(α) into face_ and adds
  /// their intensities over the support, a second forms the squares with the two means.
  Sum AccumulateFace(const float* u, const float* v, const float* z);

  TextureSampling sampling_;
  TextureNormalisation normalisation_;
  int texel_count_ = 0;
  int modes_ = 0;       // columns of M_T
  int row_floats_ = 0;  // floats per block in rows_: (4 + 3 modes) × kBlockTexels
  /// Per block: valid (1 / 0), T0 R, G, B, then for each mode M_T R, G, B; kBlockTexels each,
  /// the last block padded with invalid texels.
  std::vector<float> rows_;
  std::vector<float> coefficients_;  // α as float, as TextureModel::Predict multiplies
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> pixels_;  // the image's rows back to back, then 3 bytes
  Block block_;
  /// kFace: every texel's I_a (r, g, b), T(α) (sr, sg, sb) and weight, block after block
  /// (texel_count_ rounded up to whole blocks; empty with kTexel).
  struct FaceTexels {
    std::vector<float> r, g, b, sr, sg, sb, weight;
  } face_;
};

}  // namespace plavis::tracker
