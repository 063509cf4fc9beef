#pragma once
// The virtual speaker's "natural" video (the `natural` condition of thesis section 5.4.1.1,
// the original video): the world's own posture (not a learned model) rendered with a seeded
// procedural skin texture, coloured lips, teeth, mouth interior, eyes, brows and hair (the mesh's
// per-triangle Material), studio lighting and seeded camera noise, in the thesis's two looks:
// blue beads glued on the face, or bead-free with a closer, teleconference-like framing.

#include <cstdint>
#include <optional>
#include <vector>

#include "core/image.h"
#include "core/random.h"
#include "corpora/speaker/virtual_speaker.h"
#include "stimuli/render/renderer.h"

namespace plavis::speaker {

/// Options of the natural video.
struct NaturalOptions {
  enum class Look {
    kBeads,           ///< the recordings' look: beads on the face (those facing the camera)
    kTeleconference,  ///< no beads, a closer framing of the face
  };
  Look look = Look::kBeads;
  /// The camera; nullopt → PresentationView() for kBeads, TeleconferenceView() otherwise.
  std::optional<stimuli::View> view;
  /// σ of the Gaussian camera noise added to each 8-bit channel (0 = none).
  double camera_noise = 2.0;
  /// Seeds the skin texture and, with the frame index, the camera noise.
  std::uint64_t seed = core::kDefaultSeed;
  /// Rendered at this multiple of the view's size and box-filtered down (anti-aliasing of the
  /// lip, eye and bead borders). 1 … 4.
  int supersample = 2;
  int texture_size = 1024;  ///< side of the square procedural skin texture (texels)
  double bead_radius_mm = 1.5;
  core::Rgb bead_colour{28, 52, 150};
  /// Key + fill studio lighting in front of a grey-blue backdrop.
  stimuli::Lighting lighting = DefaultLighting();
  static stimuli::Lighting DefaultLighting();
  /// Throws InputError naming the field when a value is out of range.
  void Check() const;
};

/// The presentation view of the thesis (section 5.4.1.2: 384 × 576 px, face turned −10°).
stimuli::View PresentationView();
/// The closer teleconference framing: 3 px/mm, the face from the brows to the chin.
stimuli::View TeleconferenceView();

/// The RGB colour (0 … 1) of a material, before texture and lighting.
Eigen::Vector3f MaterialColour(Material material);

/// Renders the natural video of the virtual speaker frame by frame. The texture and the mesh
/// topology (vertices duplicated at material borders, so that lips and eyes have crisp edges,
/// with normals from the undivided mesh so that shading stays smooth) are built once.
class NaturalFilm {
 public:
  /// Throws InputError for bad options, core::Error when no GL context can be created.
  NaturalFilm(const VirtualSpeaker& speaker, NaturalOptions options = {});
  ~NaturalFilm();
  NaturalFilm(NaturalFilm&&) noexcept;
  NaturalFilm& operator=(NaturalFilm&&) noexcept;

  /// One frame of a posture of this speaker. The camera noise is seeded by (seed,
  /// frame_index): the same call gives the same pixels. Throws InputError when the posture's
  /// mesh is not the speaker's.
  core::Image Frame(const Posture& posture, int frame_index);

  /// Any other object (e.g. the calibration object) filmed by the same camera, with the same
  /// lighting, supersampling and camera noise (seeded by (seed, frame_index)).
  core::Image Shoot(const stimuli::RenderMesh& mesh, const std::vector<stimuli::Bead>& beads,
                    int frame_index);

  /// The beads of a posture drawn in kBeads: those whose normal faces the camera.
  std::vector<stimuli::Bead> VisibleBeads(const Posture& posture) const;
  const stimuli::View& view() const { return view_; }
  const NaturalOptions& options() const { return options_; }
  const core::Image& texture() const { return texture_; }

 private:
  const VirtualSpeaker* speaker_;
  NaturalOptions options_;
  stimuli::View view_;
  core::Image texture_;
  stimuli::RenderMesh mesh_;       // duplicated vertices, colours, uv, texture
  std::vector<int> source_;        // original vertex of each duplicated vertex
  std::vector<int> bead_indices_;  // speaker points in the "bead" group
  std::unique_ptr<stimuli::Renderer> renderer_;
  /// Box-filters a supersampled rendering down and adds the camera noise of a frame.
  core::Image Develop(const core::Image& rendered, int frame_index);
  /// round(σ · Φ⁻¹((k + ½) / 65536)) for the camera noise: v + offset = round(v + σ g) for an
  /// 8-bit value v, without rounding each pixel in floating point.
  std::vector<std::int16_t> noise_offsets_;
};

/// The mesh of a posture as a RenderMesh (positions only: normals computed by the renderer).
stimuli::RenderMesh PostureRenderMesh(const Posture& posture);

/// The point-light face of a world posture (thesis section 5.2.3): its mesh as the depth mesh, its
/// points split by SelectPointLightPoints (with the posture's normals).
core::Image WorldPointLight(stimuli::Renderer& renderer, const VirtualSpeaker& speaker,
                            const Posture& posture, const stimuli::PointLightOptions& options = {});

}  // namespace plavis::speaker
