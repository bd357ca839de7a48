#include "core/grid_map.h"

#include <cmath>

#include "core/status.h"

namespace lakewatch {

namespace {
constexpr double kEarthRadiusM = 6371008.8;
constexpr double kDegToRad = M_PI / 180.0;
}  // namespace

void GeoReference::ToGrid(const LonLat& p, double& x, double& y) const {
  const double east =
      kEarthRadiusM * std::cos(origin_lat * kDegToRad) * (p.lon - origin_lon) * kDegToRad;
  const double south = kEarthRadiusM * (origin_lat - p.lat) * kDegToRad;
  x = east / cell_size_m;
  y = south / cell_size_m;
}

LonLat GeoReference::FromGrid(double x, double y) const {
  const double east = x * cell_size_m;
  const double south = y * cell_size_m;
  LonLat p;
  p.lat = origin_lat - south / kEarthRadiusM / kDegToRad;
  p.lon = origin_lon + east / (kEarthRadiusM * std::cos(origin_lat * kDegToRad)) / kDegToRad;
  return p;
}

std::array<LonLat, 5> GeoReference::CellSquare(const Cell& c) const {
  return {FromGrid(c.col, c.row + 1), FromGrid(c.col + 1, c.row + 1), FromGrid(c.col + 1, c.row),
          FromGrid(c.col, c.row), FromGrid(c.col, c.row + 1)};
}

GridMap::GridMap(std::string name, int rows, int cols, std::vector<uint8_t> water)
    : name_(std::move(name)), rows_(rows), cols_(cols), water_(std::move(water)) {
  LW_CHECK(rows_ > 0 && cols_ > 0 && static_cast<int>(water_.size()) == rows_ * cols_);
  for (int i = 0; i < size(); ++i) {
    water_[i] = water_[i] ? 1 : 0;
    if (water_[i]) {
      water_indices_.push_back(i);
      water_cells_.push_back(cell(i));
    }
  }
}

std::optional<LonLat> GridMap::CellCenter(const Cell& c) const {
  if (!geo_) return std::nullopt;
  return geo_->FromGrid(c.col + 0.5, c.row + 0.5);
}

std::optional<Cell> GridMap::CellAt(const LonLat& p) const {
  if (!geo_) return std::nullopt;
  double x, y;
  geo_->ToGrid(p, x, y);
  if (!std::isfinite(x) || !std::isfinite(y)) return std::nullopt;
  const Cell c{static_cast<int>(std::floor(y)), static_cast<int>(std::floor(x))};
  if (!InBounds(c)) return std::nullopt;
  return c;
}

double WaterIoU(const GridMap& a, const GridMap& b) {
  LW_CHECK(a.rows() == b.rows() && a.cols() == b.cols());
  int inter = 0, uni = 0;
  for (int i = 0; i < a.size(); ++i) {
    inter += a.water()[i] && b.water()[i];
    uni += a.water()[i] || b.water()[i];
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / uni;
}

}  // namespace lakewatch
