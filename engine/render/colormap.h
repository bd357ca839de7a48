// Colormaps for the map layers: a value in [0, 1] to a colour, by linear
// interpolation between anchors. "contamination" runs dark blue -> teal -> green
// -> yellow (perceptually increasing lightness); land is a fixed sand colour that
// no colormap value takes.
#pragma once

#include <vector>

#include "render/image.h"

namespace lakewatch {

class Colormap {
 public:
  static const Colormap& Contamination();  // mean, truth, uncertainty, knowledge
  static const Colormap& Redundancy();     // overlap counts, white -> purple

  Rgb operator()(double value) const;  // value clamped to [0, 1]

 private:
  explicit Colormap(std::vector<Rgb> anchors) : anchors_(std::move(anchors)) {}
  std::vector<Rgb> anchors_;
};

inline constexpr Rgb kLandColour{214, 200, 160};
inline constexpr Rgb kBackground{255, 255, 255};

}  // namespace lakewatch
