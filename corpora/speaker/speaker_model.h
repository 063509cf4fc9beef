#pragma once
// The learned shape model that the virtual speaker's recordings are rendered and inverted with
// (`--model` of `plavis stimuli build`, `plavis render`, `plavis speaker record`): a model
// folder, or the virtual speaker's default model built on the fly.

#include <filesystem>
#include <memory>

#include "tracker/model/face_mesh.h"
#include "tracker/model/shape_model.h"

namespace plavis::speaker {

/// A shape model and the face mesh over its points.
struct SpeakerModel {
  std::shared_ptr<const tracker::ShapeModel> model;
  tracker::FaceMesh mesh;
};

/// The model folder `dir` (`plavis model build`; InputError naming it when it cannot be read)
/// or, when `dir` is empty, the virtual speaker's default model: its default session (the four
/// views, without the tracking films) recorded into a temporary folder of /tmp, removed on
/// return, and built with tracker::BuildModel's defaults, exactly as `plavis speaker synth` +
/// `plavis model build` would. Says so on stderr unless `quiet`.
SpeakerModel LoadOrBuildSpeakerModel(const std::filesystem::path& dir, bool quiet);

}  // namespace plavis::speaker
