#include "core/lake_generator.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "core/rng.h"

namespace lakewatch {

namespace {

constexpr uint64_t kHoldoutTag = 0x484F4C44ull << 32;  // "HOLD"
constexpr uint64_t kPondTag = 0x504F4E44ull << 32;     // "POND"

struct Point {
  double r, c;
};

// Distance from p to the segment ab, and the position t in [0, 1] of the closest point.
double SegmentDistance(Point p, Point a, Point b, double& t) {
  const double dr = b.r - a.r, dc = b.c - a.c, len2 = dr * dr + dc * dc;
  t = len2 > 0 ? std::clamp(((p.r - a.r) * dr + (p.c - a.c) * dc) / len2, 0.0, 1.0) : 0.0;
  const double er = a.r + t * dr - p.r, ec = a.c + t * dc - p.c;
  return std::sqrt(er * er + ec * ec);
}

// Value noise: a coarse lattice of U(-1, 1) values, bilinearly interpolated.
class ValueNoise {
 public:
  ValueNoise(Rng& rng, int rows, int cols, double spacing)
      : spacing_(spacing),
        lr_(static_cast<int>(rows / spacing) + 2),
        lc_(static_cast<int>(cols / spacing) + 2) {
    for (int k = 0; k < lr_ * lc_; ++k) lattice_.push_back(rng.Uniform(-1.0, 1.0));
  }
  double At(double r, double c) const {
    const double y = r / spacing_, x = c / spacing_;
    const int i = std::min(static_cast<int>(y), lr_ - 2),
              j = std::min(static_cast<int>(x), lc_ - 2);
    const double fy = y - i, fx = x - j;
    auto v = [&](int a, int b) { return lattice_[a * lc_ + b]; };
    return (1 - fy) * ((1 - fx) * v(i, j) + fx * v(i, j + 1)) +
           fy * ((1 - fx) * v(i + 1, j) + fx * v(i + 1, j + 1));
  }

 private:
  double spacing_;
  int lr_, lc_;
  std::vector<double> lattice_;
};

// The largest 4-connected set of water cells; everything else becomes land.
void KeepLargestBody(int rows, int cols, std::vector<uint8_t>& water) {
  std::vector<int> label(water.size(), -1);
  int best = -1, best_size = 0, next = 0;
  for (int start = 0; start < rows * cols; ++start) {
    if (!water[start] || label[start] >= 0) continue;
    int size = 0;
    std::deque<int> queue{start};
    label[start] = next;
    while (!queue.empty()) {
      const int k = queue.front();
      queue.pop_front();
      ++size;
      const int r = k / cols, c = k % cols;
      const int nb[4][2] = {{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}};
      for (const auto& n : nb) {
        if (n[0] < 0 || n[0] >= rows || n[1] < 0 || n[1] >= cols) continue;
        const int m = n[0] * cols + n[1];
        if (water[m] && label[m] < 0) label[m] = next, queue.push_back(m);
      }
    }
    if (size > best_size) best_size = size, best = next;
    ++next;
  }
  for (size_t k = 0; k < water.size(); ++k) water[k] = label[k] == best && best >= 0;
}

// One attempt at a lake on a rows x cols grid; may come out too small.
std::vector<uint8_t> DrawWater(Rng& rng, int rows, int cols, const LakeShape& shape) {
  const double side = std::min(rows, cols);
  auto inside = [&](double margin) {
    return Point{rng.Uniform(margin * rows, (1 - margin) * rows),
                 rng.Uniform(margin * cols, (1 - margin) * cols)};
  };
  // The spine and its half-widths.
  const int spine_points = 2 + static_cast<int>(rng.UniformInt(4));
  std::vector<Point> spine;
  std::vector<double> width;
  for (int k = 0; k < spine_points; ++k) {
    spine.push_back(inside(0.2));
    width.push_back(rng.Uniform(0.10, 0.28) * side);
  }
  // Narrow arms: random walks from a spine point.
  struct Arm {
    std::vector<Point> path;
    double width;
  };
  std::vector<Arm> arms;
  const int arm_count = std::min(3, static_cast<int>(rng.Uniform() * 2.0 * shape.arm_rate));
  for (int a = 0; a < arm_count; ++a) {
    Arm arm{{spine[rng.UniformInt(spine.size())]}, rng.Uniform(1.0, 2.5)};
    double heading = rng.Uniform(0.0, 2.0 * M_PI);
    const int legs = 2 + static_cast<int>(rng.UniformInt(3));
    for (int k = 0; k < legs; ++k) {
      heading += rng.Uniform(-0.8, 0.8);
      const double len = rng.Uniform(0.15, 0.35) * side;
      const Point& p = arm.path.back();
      arm.path.push_back({std::clamp(p.r + len * std::sin(heading), 1.0, rows - 2.0),
                          std::clamp(p.c + len * std::cos(heading), 1.0, cols - 2.0)});
    }
    arms.push_back(arm);
  }
  ValueNoise coarse(rng, rows, cols, std::max(4.0, side / 5.0));
  ValueNoise fine(rng, rows, cols, std::max(2.0, side / 14.0));
  const double noise = rng.Uniform(0.15, 0.4);

  std::vector<uint8_t> water(static_cast<size_t>(rows) * cols, 0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const Point p{r + 0.5, c + 0.5};
      // Body: 1 on the spine, falling to 0 at the local half-width (interpolated).
      double f = -1.0;
      for (size_t k = 0; k + 1 < spine.size(); ++k) {
        double t = 0.0;
        const double d = SegmentDistance(p, spine[k], spine[k + 1], t);
        const double w = (1 - t) * width[k] + t * width[k + 1];
        f = std::max(f, 1.0 - d / w);
      }
      f += noise * (0.7 * coarse.At(p.r, p.c) + 0.3 * fine.At(p.r, p.c));
      for (const Arm& arm : arms)
        for (size_t k = 0; k + 1 < arm.path.size(); ++k) {
          double t = 0.0;
          if (SegmentDistance(p, arm.path[k], arm.path[k + 1], t) <= arm.width)
            f = std::max(f, 1.0);
        }
      // A one-cell land margin all round: the shore is inside the grid.
      const bool edge = r == 0 || c == 0 || r == rows - 1 || c == cols - 1;
      water[r * cols + c] = !edge && f > 0.0;
    }
  // Islands: discs of land centred on water cells well inside the body.
  const int island_count = std::min(4, static_cast<int>(rng.Uniform() * 2.0 * shape.island_rate));
  for (int k = 0; k < island_count; ++k) {
    const Point centre = inside(0.15);
    const double radius = rng.Uniform(1.0, std::max(1.5, side / 14.0));
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const double dr = r + 0.5 - centre.r, dc = c + 0.5 - centre.c;
        if (dr * dr + dc * dc <= radius * radius) water[r * cols + c] = 0;
      }
  }
  KeepLargestBody(rows, cols, water);
  return water;
}

// Crops to the water's bounding box plus one land cell on each side.
GridMap Crop(const std::string& name, int rows, int cols, const std::vector<uint8_t>& water) {
  int r0 = rows, r1 = -1, c0 = cols, c1 = -1;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (water[r * cols + c])
        r0 = std::min(r0, r), r1 = std::max(r1, r), c0 = std::min(c0, c), c1 = std::max(c1, c);
  const int out_rows = r1 - r0 + 3, out_cols = c1 - c0 + 3;
  std::vector<uint8_t> grid(static_cast<size_t>(out_rows) * out_cols, 0);
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c)
      grid[(r - r0 + 1) * out_cols + (c - c0 + 1)] = water[r * cols + c];
  return GridMap(name, out_rows, out_cols, std::move(grid));
}

// The 8 water cells nearest, along water, to a random shore cell.
std::vector<Cell> LaunchCells(const GridMap& map, Rng& rng) {
  std::vector<Cell> shore;
  for (const Cell& w : map.water_cells()) {
    const Cell nb[4] = {
        {w.row - 1, w.col}, {w.row + 1, w.col}, {w.row, w.col - 1}, {w.row, w.col + 1}};
    if (std::any_of(std::begin(nb), std::end(nb), [&](const Cell& n) { return !map.IsWater(n); }))
      shore.push_back(w);
  }
  const Cell start = shore[rng.UniformInt(shore.size())];
  std::vector<Cell> out;
  std::vector<uint8_t> seen(map.size(), 0);
  std::deque<Cell> queue{start};
  seen[map.index(start)] = 1;
  while (!queue.empty() && out.size() < 8) {
    const Cell c = queue.front();
    queue.pop_front();
    out.push_back(c);
    const Cell nb[4] = {
        {c.row - 1, c.col}, {c.row + 1, c.col}, {c.row, c.col - 1}, {c.row, c.col + 1}};
    for (const Cell& n : nb)
      if (map.IsWater(n) && !seen[map.index(n)]) seen[map.index(n)] = 1, queue.push_back(n);
  }
  return out;
}

GridMap Generate(uint64_t seed, const std::string& name, const LakeShape& shape) {
  for (uint64_t attempt = 0;; ++attempt) {
    Rng rng = Rng::ForStream(seed, attempt, Stream::kLake);
    const int rows =
        shape.min_side + static_cast<int>(rng.UniformInt(shape.max_side - shape.min_side + 1));
    const double aspect = std::exp(rng.Uniform(-0.6, 0.6));
    const int cols =
        std::clamp(static_cast<int>(std::lround(rows * aspect)), shape.min_side, shape.max_side);
    const std::vector<uint8_t> water = DrawWater(rng, rows, cols, shape);
    const int count = static_cast<int>(std::count(water.begin(), water.end(), 1));
    if (count < std::max(shape.min_water, 8) && attempt < 50) continue;
    LW_CHECK(count >= 8);
    GridMap map = Crop(name, rows, cols, water);
    map.set_deployment_cells(LaunchCells(map, rng));
    return map;
  }
}

}  // namespace

GridMap GenerateLake(uint32_t seed, const LakeShape& shape) {
  GridMap map = Generate(seed, "lake-" + std::to_string(seed), shape);
  map.set_title("Generated lake " + std::to_string(seed));
  return map;
}

LakeShape PondShape() {
  LakeShape pond;
  pond.min_side = 14, pond.max_side = 30;
  pond.arm_rate = 0.5, pond.island_rate = 0.75;
  pond.min_water = 80;
  return pond;
}

GridMap GeneratePond(uint32_t seed) {
  GridMap map = Generate(kPondTag | seed, "pond-" + std::to_string(seed), PondShape());
  map.set_title("Generated pond " + std::to_string(seed));
  return map;
}

const std::vector<HoldoutLake>& HoldoutLakes() {
  static const std::vector<HoldoutLake> lakes = [] {
    LakeShape pond;
    pond.min_side = pond.max_side = 22;
    pond.min_water = 150;
    LakeShape reservoir;
    reservoir.min_side = 100, reservoir.max_side = 120;
    reservoir.min_water = 3000;
    LakeShape arms;
    arms.min_side = 56, arms.max_side = 72;
    arms.arm_rate = 2.0, arms.island_rate = 2.0;
    return std::vector<HoldoutLake>{
        {"holdout-pond", "a small pond, much smaller than Ypacarai's grid", pond, 1},
        {"holdout-reservoir", "a reservoir larger than Ypacarai's grid", reservoir, 2},
        {"holdout-arms", "a lake with narrow arms and islands", arms, 3},
    };
  }();
  return lakes;
}

bool IsGeneratedLakeName(const std::string& name) {
  if (name.rfind("lake-", 0) == 0 || name.rfind("pond-", 0) == 0) return true;
  for (const HoldoutLake& h : HoldoutLakes())
    if (h.name == name) return true;
  return false;
}

Result<GridMap> GeneratedLakeByName(const std::string& name) {
  for (const HoldoutLake& h : HoldoutLakes())
    if (h.name == name) {
      GridMap map = Generate(kHoldoutTag | h.index, h.name, h.shape);
      map.set_title("Hold-out lake: " + h.description);
      return map;
    }
  for (const char* prefix : {"lake-", "pond-"}) {
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string digits = name.substr(5);
    if (!digits.empty() && digits.size() <= 10 &&
        std::all_of(digits.begin(), digits.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) {
      const uint64_t seed = std::stoull(digits);
      if (seed <= std::numeric_limits<uint32_t>::max())
        return std::string(prefix) == "lake-" ? GenerateLake(static_cast<uint32_t>(seed))
                                              : GeneratePond(static_cast<uint32_t>(seed));
    }
    return Status::InvalidArgument("map \"" + name + "\": a generated lake is named " + prefix +
                                   "SEED, SEED from 0 to 4294967295");
  }
  return Status::InvalidArgument("map \"" + name + "\" is not a generated lake");
}

}  // namespace lakewatch
