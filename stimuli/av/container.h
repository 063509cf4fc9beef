#pragma once
// The containers of the stimuli and their names, apart from the encoders so that what names a
// container (a stimulus-set design, its manifest) needs no FFmpeg.

#include <array>
#include <string_view>

namespace plavis::stimuli {

/// The two browser-playable containers of the experiment pages.
enum class Container {
  kMp4,   ///< H.264 yuv420p + AAC, "faststart" (moov atom before mdat)
  kWebm,  ///< VP9 yuv420p + Opus
};

/// Every Container, in the order of the designs' documentation.
inline constexpr std::array<Container, 2> kContainers = {Container::kMp4, Container::kWebm};

/// "mp4" or "webm" (the libavformat muxer name, also the file extension without the dot, and
/// the name in a stimulus-set design and its manifest).
std::string_view ContainerName(Container container);
/// The container of that name; InputError("<what>: expected mp4 or webm, got <name>")
/// otherwise (`what` names the field or option, e.g. core::FieldLocation(file, "containers")).
Container ParseContainer(std::string_view name, std::string_view what);

}  // namespace plavis::stimuli
