#include "render/colormap.h"

#include <algorithm>
#include <cmath>

namespace lakewatch {

const Colormap& Colormap::Contamination() {
  static const Colormap map({{32, 26, 92},
                             {38, 84, 140},
                             {30, 140, 140},
                             {70, 186, 100},
                             {190, 222, 50},
                             {253, 231, 37}});
  return map;
}

const Colormap& Colormap::Redundancy() {
  static const Colormap map({{250, 250, 250}, {190, 170, 220}, {110, 60, 160}, {60, 10, 90}});
  return map;
}

Rgb Colormap::operator()(double value) const {
  const double v = std::clamp(std::isfinite(value) ? value : 0.0, 0.0, 1.0);
  const double x = v * (anchors_.size() - 1);
  const size_t i = std::min(static_cast<size_t>(x), anchors_.size() - 2);
  const double f = x - i;
  const Rgb& a = anchors_[i];
  const Rgb& b = anchors_[i + 1];
  auto mix = [f](uint8_t p, uint8_t q) {
    return static_cast<uint8_t>(std::lround(p + (q - p) * f));
  };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

}  // namespace lakewatch
