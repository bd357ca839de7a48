#include "core/lake_generator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <set>

#include "core/map_library.h"

namespace lakewatch {
namespace {

// Number of 4-connected components of cells with water == `value`, and how many of the
// land ones touch no edge (islands).
struct Components {
  int water = 0;
  int islands = 0;
};
Components Count(const GridMap& m) {
  Components out;
  std::vector<int> seen(m.size(), 0);
  for (int k = 0; k < m.size(); ++k) {
    if (seen[k]) continue;
    const uint8_t value = m.water()[k];
    bool edge = false;
    std::deque<int> q{k};
    seen[k] = 1;
    while (!q.empty()) {
      const Cell c = m.cell(q.front());
      q.pop_front();
      if (c.row == 0 || c.col == 0 || c.row == m.rows() - 1 || c.col == m.cols() - 1) edge = true;
      const Cell nb[4] = {
          {c.row - 1, c.col}, {c.row + 1, c.col}, {c.row, c.col - 1}, {c.row, c.col + 1}};
      for (const Cell& n : nb)
        if (m.InBounds(n) && !seen[m.index(n)] && m.water()[m.index(n)] == value)
          seen[m.index(n)] = 1, q.push_back(m.index(n));
    }
    if (value)
      ++out.water;
    else if (!edge)
      ++out.islands;
  }
  return out;
}

TEST(LakeGenerator, ALakeIsItsSeed) {
  const GridMap a = GenerateLake(17), b = GenerateLake(17), c = GenerateLake(18);
  EXPECT_EQ(a.water(), b.water());
  EXPECT_EQ(a.deployment_cells().size(), b.deployment_cells().size());
  EXPECT_NE(a.water(), c.water());
  EXPECT_EQ(a.name(), "lake-17");
}

TEST(LakeGenerator, LakesAreOneBodyOfWaterWithShoresIslandsAndAWideRangeOfSizes) {
  int min_side = 1000, max_side = 0, with_islands = 0, non_convex = 0;
  std::set<std::pair<int, int>> sizes;
  const int n = 120;
  for (uint32_t seed = 0; seed < n; ++seed) {
    const GridMap m = GenerateLake(seed);
    SCOPED_TRACE(m.name());
    ASSERT_GE(m.water_cells().size(), 150u);
    const Components c = Count(m);
    EXPECT_EQ(c.water, 1);
    // A land margin all round.
    for (int r = 0; r < m.rows(); ++r)
      EXPECT_FALSE(m.IsWater({r, 0}) || m.IsWater({r, m.cols() - 1}));
    for (int col = 0; col < m.cols(); ++col)
      EXPECT_FALSE(m.IsWater({0, col}) || m.IsWater({m.rows() - 1, col}));
    // Eight distinct water cells to start from.
    ASSERT_EQ(m.deployment_cells().size(), 8u);
    std::set<std::pair<int, int>> starts;
    for (const Cell& d : m.deployment_cells()) {
      EXPECT_TRUE(m.IsWater(d));
      starts.insert({d.row, d.col});
    }
    EXPECT_EQ(starts.size(), 8u);
    with_islands += c.islands > 0;
    // Non-convex shores: water fills well under the bounding box.
    non_convex += m.water_cells().size() < 0.7 * (m.rows() - 2) * (m.cols() - 2);
    min_side = std::min({min_side, m.rows(), m.cols()});
    max_side = std::max({max_side, m.rows(), m.cols()});
    sizes.insert({m.rows(), m.cols()});
  }
  EXPECT_LT(min_side, 25);
  EXPECT_GT(max_side, 70);
  EXPECT_GT(sizes.size(), n / 2u);
  EXPECT_GT(with_islands, n / 5);
  EXPECT_GT(non_convex, n / 2);
}

TEST(LakeGenerator, HoldOutLakesAreNamedAndSpanSizes) {
  ASSERT_EQ(HoldoutLakes().size(), 3u);
  const GridMap pond = GeneratedLakeByName("holdout-pond").take();
  const GridMap reservoir = GeneratedLakeByName("holdout-reservoir").take();
  const GridMap arms = GeneratedLakeByName("holdout-arms").take();
  EXPECT_LT(pond.rows() * pond.cols(), 58 * 38 / 3);
  EXPECT_GT(reservoir.rows() * reservoir.cols(), 58 * 38);
  EXPECT_GT(reservoir.water_cells().size(), 827u);
  EXPECT_EQ(Count(arms).water, 1);
  // The same name gives the same lake; none of them is a training lake's grid.
  EXPECT_EQ(GeneratedLakeByName("holdout-arms").value().water(), arms.water());
  for (uint32_t seed = 0; seed < 4; ++seed) EXPECT_NE(GenerateLake(seed).water(), pond.water());
}

TEST(LakeGenerator, PondsAreSmallLakesOfAStreamOfTheirOwn) {
  const LakeShape shape = PondShape();
  size_t pond_cells = 0, lake_cells = 0;
  const int n = 60;
  for (uint32_t seed = 0; seed < n; ++seed) {
    const GridMap p = GeneratePond(seed);
    SCOPED_TRACE(p.name());
    EXPECT_EQ(p.name(), "pond-" + std::to_string(seed));
    ASSERT_GE(p.water_cells().size(), static_cast<size_t>(shape.min_water));
    EXPECT_EQ(Count(p).water, 1);
    EXPECT_LE(std::max(p.rows(), p.cols()), shape.max_side);
    ASSERT_EQ(p.deployment_cells().size(), 8u);
    for (const Cell& d : p.deployment_cells()) EXPECT_TRUE(p.IsWater(d));
    // Not the training lake of the same seed.
    EXPECT_NE(p.water(), GenerateLake(seed).water());
    pond_cells += p.water_cells().size();
    lake_cells += GenerateLake(seed).water_cells().size();
  }
  // Ypacarai has 827 water cells; a pond is a few hundred at most, a lake ~2000 on average.
  EXPECT_LT(pond_cells / n, 400u);
  EXPECT_GT(lake_cells, 4 * pond_cells);
  EXPECT_EQ(GeneratePond(7).water(), GeneratePond(7).water());
  EXPECT_NE(GeneratePond(7).water(), GeneratePond(8).water());
}

TEST(LakeGenerator, NamesLoadThroughTheMapLibraryAndBadOnesAreRefusedInWords) {
  Result<GridMap> m = LoadBuiltinMap("lake-42");
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_EQ(m.value().water(), GenerateLake(42).water());
  EXPECT_TRUE(LoadBuiltinMap("holdout-pond").ok());
  Result<GridMap> pond = LoadBuiltinMap("pond-42");
  ASSERT_TRUE(pond.ok()) << pond.message();
  EXPECT_EQ(pond.value().water(), GeneratePond(42).water());
  Result<GridMap> bad_pond = LoadBuiltinMap("pond-4x");
  ASSERT_FALSE(bad_pond.ok());
  EXPECT_NE(bad_pond.message().find("pond-SEED, SEED from 0 to 4294967295"), std::string::npos)
      << bad_pond.message();
  Result<GridMap> bad = LoadBuiltinMap("lake-99999999999");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("lake-SEED, SEED from 0 to 4294967295"), std::string::npos)
      << bad.message();
  Result<GridMap> unknown = LoadBuiltinMap("no-such-lake");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.message().find("holdout-pond"), std::string::npos) << unknown.message();
}

}  // namespace
}  // namespace lakewatch
