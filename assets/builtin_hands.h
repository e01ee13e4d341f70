#pragma once

// The built-in hands' files, embedded at build time from assets/hands/ (see
// assets/hands/embed.cmake), so the tool works with no external files.
namespace gd::assets::internal {

struct EmbeddedHand {
  const char* name;
  const char* mjcf;
  const char* sidecar_yaml;
};
extern const EmbeddedHand kEmbeddedHands[];
extern const int kNumEmbeddedHands;

}  // namespace gd::assets::internal
