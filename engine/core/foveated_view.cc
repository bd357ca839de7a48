#include "core/foveated_view.h"

#include <algorithm>

#include "core/status.h"

namespace lakewatch {

namespace {

// Summed-area table of one channel: S(r, c) = sum of o over rows < r, cols < c.
void Integral(const float* channel, int rows, int cols, std::vector<double>& s) {
  s.assign(static_cast<size_t>(rows + 1) * (cols + 1), 0.0);
  for (int r = 0; r < rows; ++r) {
    double row_sum = 0.0;
    for (int c = 0; c < cols; ++c) {
      row_sum += channel[r * cols + c];
      s[(r + 1) * (cols + 1) + c + 1] = s[r * (cols + 1) + c + 1] + row_sum;
    }
  }
}

// Sum over rows [r0, r1) x cols [c0, c1), clipped to the map.
double BoxSum(const std::vector<double>& s, int rows, int cols, int r0, int r1, int c0, int c1) {
  r0 = std::clamp(r0, 0, rows), r1 = std::clamp(r1, 0, rows);
  c0 = std::clamp(c0, 0, cols), c1 = std::clamp(c1, 0, cols);
  if (r0 >= r1 || c0 >= c1) return 0.0;
  const int w = cols + 1;
  return s[r1 * w + c1] - s[r0 * w + c1] - s[r1 * w + c0] + s[r0 * w + c0];
}

}  // namespace

void BuildFoveatedView(const Observation& o, float* out) {
  const int rows = o.rows, cols = o.cols, n = kFoveatedWindow, half = kFoveatedWindow / 2;
  LW_CHECK(rows > 0 && cols > 0 && o.observer.row >= 0 && o.observer.row < rows &&
           o.observer.col >= 0 && o.observer.col < cols);
  LW_CHECK(o.channels == kObservationChannels || o.channels == kObservationChannelsWithUncertainty);
  std::fill(out, out + FoveatedSize(o.channels), 0.0f);
  const size_t hw = static_cast<size_t>(rows) * cols;
  std::vector<double> table;
  auto plane = [&](int level, int channel) { return out + (level * o.channels + channel) * n * n; };

  // Averaged channels: water, mean, knowledge, and the uncertainty where observed.
  std::vector<int> averaged = {0, 1, 2};
  if (o.channels > kUncertaintyPlane) averaged.push_back(kUncertaintyPlane);
  for (int ch : averaged) {
    Integral(o.data.data() + ch * hw, rows, cols, table);
    for (int level = 0; level < 4; ++level) {
      const int s = kFoveatedScales[level];
      float* p = plane(level, ch);
      for (int i = 0; i < n; ++i) {
        const int r0 = o.observer.row + (i - half) * s - s / 2;
        for (int j = 0; j < n; ++j) {
          const int c0 = o.observer.col + (j - half) * s - s / 2;
          p[i * n + j] =
              static_cast<float>(BoxSum(table, rows, cols, r0, r0 + s, c0, c0 + s) / (s * s));
        }
      }
    }
    float* p = plane(4, ch);
    for (int i = 0; i < n; ++i) {
      const int r0 = i * rows / n, r1 = std::max(r0 + 1, (i + 1) * rows / n);
      for (int j = 0; j < n; ++j) {
        const int c0 = j * cols / n, c1 = std::max(c0 + 1, (j + 1) * cols / n);
        p[i * n + j] =
            static_cast<float>(BoxSum(table, rows, cols, r0, r1, c0, c1) / ((r1 - r0) * (c1 - c0)));
      }
    }
  }

  // Max-pooled channels: the observer's and the other vehicles' k values (few cells).
  for (int ch = 3; ch < 5; ++ch) {
    const float* src = o.data.data() + ch * hw;
    for (size_t k = 0; k < hw; ++k) {
      if (src[k] == 0.0f) continue;
      const int r = static_cast<int>(k) / cols, c = static_cast<int>(k) % cols;
      for (int level = 0; level < 4; ++level) {
        const int s = kFoveatedScales[level];
        const int i = FoveatedBlock(r - o.observer.row, s),
                  j = FoveatedBlock(c - o.observer.col, s);
        if (i < 0 || i >= n || j < 0 || j >= n) continue;
        float& v = plane(level, ch)[i * n + j];
        v = std::max(v, src[k]);
      }
      // Global block of row r: the i with floor(i H / n) <= r < floor((i + 1) H / n).
      int i = std::min(n - 1, r * n / rows), j = std::min(n - 1, c * n / cols);
      while (i > 0 && i * rows / n > r) --i;
      while (i < n - 1 && (i + 1) * rows / n <= r) ++i;
      while (j > 0 && j * cols / n > c) --j;
      while (j < n - 1 && (j + 1) * cols / n <= c) ++j;
      float& v = plane(4, ch)[i * n + j];
      v = std::max(v, src[k]);
    }
  }
}

}  // namespace lakewatch
