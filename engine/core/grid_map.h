// GridMap: the navigation map M (paper §III-A). 1 = navigable water, 0 = land.
// A map knows its georeference (north-west corner and cell size), so cells
// convert to lon/lat and back, and it carries its deployment cells.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/cell.h"

namespace lakewatch {

struct LonLat {
  double lon = 0.0;
  double lat = 0.0;
};

// A local equirectangular projection anchored at the grid's north-west corner:
//   east  = R cos(lat0) (lon - lon0)     south = R (lat0 - lat)     (radians, R = 6371008.8 m)
// Accurate to well under a cell over a lake or port (tens of km).
struct GeoReference {
  double origin_lon = 0.0;  // longitude of the north-west corner of cell (0, 0)
  double origin_lat = 0.0;  // latitude of that corner
  double cell_size_m = 250.0;

  // Grid coordinates (x = col, y = row, continuous; cell (r, c) spans [c, c+1) x [r, r+1)).
  void ToGrid(const LonLat& p, double& x, double& y) const;
  LonLat FromGrid(double x, double y) const;
  // The square of a cell as a closed ring (its first corner again last), counter-clockwise
  // from its south-west corner, as GeoJSON polygons want it (RFC 7946).
  std::array<LonLat, 5> CellSquare(const Cell& c) const;
};

class GridMap {
 public:
  GridMap() = default;
  GridMap(std::string name, int rows, int cols, std::vector<uint8_t> water);

  const std::string& name() const { return name_; }
  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int size() const { return rows_ * cols_; }
  int index(const Cell& c) const { return c.row * cols_ + c.col; }
  Cell cell(int index) const { return {index / cols_, index % cols_}; }
  bool InBounds(const Cell& c) const {
    return c.row >= 0 && c.row < rows_ && c.col >= 0 && c.col < cols_;
  }
  // Out-of-bounds cells are not water.
  bool IsWater(const Cell& c) const { return InBounds(c) && water_[index(c)] != 0; }
  const std::vector<uint8_t>& water() const { return water_; }
  // Water cells in row-major order, and their flat indices.
  const std::vector<Cell>& water_cells() const { return water_cells_; }
  const std::vector<int>& water_indices() const { return water_indices_; }

  const std::optional<GeoReference>& geo() const { return geo_; }
  void set_geo(const GeoReference& geo) { geo_ = geo; }
  // Centre of a cell in lon/lat; needs a georeference.
  std::optional<LonLat> CellCenter(const Cell& c) const;
  // The cell containing a lon/lat point, if the map is georeferenced and the point on it.
  std::optional<Cell> CellAt(const LonLat& p) const;

  const std::vector<Cell>& deployment_cells() const { return deployment_cells_; }
  void set_deployment_cells(std::vector<Cell> cells) { deployment_cells_ = std::move(cells); }

  const std::string& title() const { return title_; }
  void set_title(std::string title) { title_ = std::move(title); }

 private:
  std::string name_;
  std::string title_;
  int rows_ = 0;
  int cols_ = 0;
  std::vector<uint8_t> water_;
  std::vector<Cell> water_cells_;
  std::vector<int> water_indices_;
  std::optional<GeoReference> geo_;
  std::vector<Cell> deployment_cells_;
};

// Intersection over union of the water cells of two maps of the same shape.
double WaterIoU(const GridMap& a, const GridMap& b);

}  // namespace lakewatch
