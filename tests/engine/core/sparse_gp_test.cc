#include "core/sparse_gp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/gp_surrogate.h"
#include "core/map_library.h"
#include "core/scenario.h"
#include "engine/core/gp_test_samples.h"
#include "test_maps.h"

namespace lakewatch {
namespace {

using testing::AllCells;
using testing::RandomBatches;

GpConfig Sparse(int inducing_points) {
  GpConfig c;
  c.fit = HyperparameterFit::kFixed;
  c.precision = Precision::kFloat64;
  c.backend = GpBackend::kSparse;
  c.inducing_points = inducing_points;
  return c;
}

double Kernel(const Cell& a, const Cell& b, double l, double s) {
  return s * std::exp(-SquaredDistance(a, b) / (2 * l * l));
}

// The smallest spacing whose lattice keeps within the points asked: on an open 80 x 80
// lake, 400 points ask for spacing 4 (a 20 x 20 lattice); spacing 3 would need 27 x 27.
TEST(SparseGp, TheLatticeIsTheFinestThatKeepsWithinThePointsAsked) {
  const GridMap lake = testing::OpenLake(80, 80);
  SparseGp gp(Sparse(400), lake.rows(), lake.cols(), lake.water_cells(), 100);
  EXPECT_EQ(gp.lattice_spacing(), 4);
  EXPECT_LE(gp.inducing_points(), 400);
  SparseGp finer(Sparse(27 * 27), lake.rows(), lake.cols(), lake.water_cells(), 100);
  EXPECT_EQ(finer.lattice_spacing(), 3);
  for (const Cell& u : gp.inducing_cells()) {
    EXPECT_EQ((u.row - gp.inducing_cells()[0].row) % 4, 0);
    EXPECT_EQ((u.col - gp.inducing_cells()[0].col) % 4, 0);
  }
}

// An inducing point on every cell makes DTC the exact GP: Q_ff = K_ff. Up to K_uu's jitter
// (1e-6 s), so the tolerance is that jitter's effect, not 1e-9.
TEST(SparseGp, WithAnInducingPointOnEveryCellItIsTheExactGp) {
  const int rows = 12, cols = 10;
  GpConfig exact_config = Sparse(rows * cols);
  exact_config.backend = GpBackend::kExact;
  SparseGp sparse(Sparse(rows * cols), rows, cols, AllCells(rows, cols), rows * cols);
  GpSurrogate exact(exact_config, rows, cols, AllCells(rows, cols), rows * cols);
  ASSERT_EQ(sparse.lattice_spacing(), 1);
  for (GpModel* gp : {static_cast<GpModel*>(&sparse), static_cast<GpModel*>(&exact)})
    gp->SetHyperparameters(2.0, 0.07);
  double worst_mean = 0.0, worst_std = 0.0;
  for (const auto& batch : RandomBatches(20, rows, cols, 3)) {
    sparse.AddSamples(batch);
    exact.AddSamples(batch);
    sparse.Predict();
    exact.Predict();
    for (int i = 0; i < rows * cols; ++i) {
      worst_mean = std::max(worst_mean, std::abs(sparse.mean()[i] - exact.mean()[i]));
      worst_std = std::max(worst_std, std::abs(sparse.stddev()[i] - exact.stddev()[i]));
    }
  }
  EXPECT_LT(worst_mean, 2e-4);
  EXPECT_LT(worst_std, 2e-4);
  EXPECT_GT(worst_std, 0.0);  // two implementations, not one
}

// The rank-1 updates between rebuilds equal a rebuild from scratch after every batch, on
// random sequences of new, fused and replaced samples, under both sample rules.
TEST(SparseGp, TheIncrementalPosteriorEqualsARebuildOnEverySequence) {
  for (SampleRule rule : {SampleRule::kLowestVariance, SampleRule::kPrecision}) {
    GpConfig config = Sparse(30);
    config.sample_rule = rule;
    const int rows = 14, cols = 13;
    SparseGp incremental(config, rows, cols, AllCells(rows, cols), rows * cols),
        rebuilt(config, rows, cols, AllCells(rows, cols), rows * cols);
    ASSERT_GT(incremental.lattice_spacing(), 1);
    for (SparseGp* gp : {&incremental, &rebuilt}) gp->SetHyperparameters(3.0, 0.09);
    int revisits = 0;
    double worst = 0.0;
    for (const auto& batch : RandomBatches(80, rows, cols, 17)) {
      const int before = incremental.num_samples();
      incremental.AddSamples(batch);
      rebuilt.AddSamples(batch);
      revisits += before + static_cast<int>(batch.size()) - incremental.num_samples();
      incremental.Predict();
      rebuilt.Invalidate();
      rebuilt.Predict();
      for (int i = 0; i < rows * cols; ++i) {
        worst = std::max(worst, std::abs(incremental.stddev()[i] - rebuilt.stddev()[i]));
        ASSERT_NEAR(incremental.mean()[i], rebuilt.mean()[i], 1e-9) << "cell " << i;
      }
    }
    EXPECT_GT(revisits, 100);
    EXPECT_LT(worst, 1e-9) << (rule == SampleRule::kPrecision ? "precision" : "lowest variance");
  }
}

// Fused by precision, a cell's readings give the DTC posterior of keeping every one of
// them: against the DTC formulas (sparse_gp.h) evaluated densely over all raw readings.
TEST(SparseGp, ReadingsFusedByPrecisionEqualKeepingEveryReading) {
  GpConfig config = Sparse(40);
  config.sample_rule = SampleRule::kPrecision;
  const int rows = 11, cols = 12;
  const double l = 2.6, s = 0.05;
  SparseGp fused(config, rows, cols, AllCells(rows, cols), rows * cols);
  fused.SetHyperparameters(l, s);
  std::vector<GpSample> raw;
  for (const auto& batch : RandomBatches(60, rows, cols, 9)) {
    fused.AddSamples(batch);
    raw.insert(raw.end(), batch.begin(), batch.end());
  }
  fused.Predict();
  ASSERT_LT(fused.num_samples(), static_cast<int>(raw.size()) - 60);
  const std::vector<Cell> u = fused.inducing_cells();
  const int m = static_cast<int>(u.size());
  Eigen::MatrixXd kuu(m, m), a(m, m);
  for (int j = 0; j < m; ++j)
    for (int k = 0; k < m; ++k)
      kuu(j, k) = Kernel(u[j], u[k], l, s) + (j == k ? fused.jitter() : 0);
  a = kuu;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(m), v(m);
  for (const GpSample& r : raw) {
    for (int j = 0; j < m; ++j) v[j] = Kernel(r.cell, u[j], l, s);
    a += v * v.transpose() / r.noise_variance;
    b += v * (r.y / r.noise_variance);
  }
  const Eigen::LDLT<Eigen::MatrixXd> kuu_solver(kuu), a_solver(a);
  const Eigen::VectorXd beta = a_solver.solve(b);
  const std::vector<Cell> cells = AllCells(rows, cols);
  for (size_t c = 0; c < cells.size(); ++c) {
    for (int j = 0; j < m; ++j) v[j] = Kernel(cells[c], u[j], l, s);
    const double var =
        std::max(s - v.dot(kuu_solver.solve(v)) + v.dot(a_solver.solve(v)), config.variance_floor);
    ASSERT_NEAR(fused.mean()[c], v.dot(beta), 1e-9) << "cell " << c;
    ASSERT_NEAR(fused.stddev()[c], std::sqrt(var), 1e-8) << "cell " << c;
  }
}

// The fit sees every stride-th sample, never more than fit_samples, spread over the
// whole sequence; the hyperparameters it finds are the sparse GP's.
TEST(SparseGp, TheFitSeesABoundedSpreadOfTheSamples) {
  GpConfig config = Sparse(60);
  config.fit = HyperparameterFit::kReference;
  config.fit_samples = 32;
  const int rows = 30, cols = 30;
  SparseGp gp(config, rows, cols, AllCells(rows, cols), rows * cols);
  int most = 0;
  for (const auto& batch : RandomBatches(60, rows, cols, 21)) {
    gp.AddSamples(batch);
    gp.Fit();
    gp.Predict();
    most = std::max(most, gp.fit_sample_count());
    EXPECT_LE(gp.fit_sample_count(), 32);
  }
  ASSERT_GT(gp.num_samples(), 150);
  EXPECT_GE(most, 16);  // the stride doubles only when the next sample would pass the bound
  EXPECT_NE(gp.length_scale(), config.length_scale_init);
  EXPECT_NE(gp.output_scale(), config.output_scale_init);
}

// On the paper's lake at its own scale, 400 inducing points give the exact GP's map
// closely: the mean and the std within 1e-4 everywhere after a lawn of
// readings (fixed hyperparameters, the reference's initial ones).
TEST(SparseGp, CloseToTheExactGpOnThePapersLake) {
  const GridMap lake = LoadBuiltinMap("ypacarai").take();
  GpConfig config = Sparse(400);
  GpConfig exact_config = config;
  exact_config.backend = GpBackend::kExact;
  const std::vector<Cell>& water = lake.water_cells();
  SparseGp sparse(config, lake.rows(), lake.cols(), water, static_cast<int>(water.size()));
  GpSurrogate exact(exact_config, lake.rows(), lake.cols(), water, static_cast<int>(water.size()));
  std::vector<GpSample> readings;
  for (size_t i = 0; i < water.size(); i += 7) {
    const Cell& c = water[i];
    readings.push_back({c, 0.5 + 0.4 * std::sin(c.row / 6.0) * std::cos(c.col / 5.0), 0.01});
  }
  sparse.AddSamples(readings);
  exact.AddSamples(readings);
  sparse.Predict();
  exact.Predict();
  std::printf("sparse vs exact: mean %.2e, std %.2e, %d points at spacing %d\n",
              (sparse.mean() - exact.mean()).lpNorm<Eigen::Infinity>(),
              (sparse.stddev() - exact.stddev()).lpNorm<Eigen::Infinity>(),
              sparse.inducing_points(), sparse.lattice_spacing());
  EXPECT_LT((sparse.mean() - exact.mean()).lpNorm<Eigen::Infinity>(), 1e-4);
  EXPECT_LT((sparse.stddev() - exact.stddev()).lpNorm<Eigen::Infinity>(), 1e-4);
  EXPECT_LT(sparse.MemoryBytes(), exact.MemoryBytes());
}

// gp.backend auto: exact while its buffers fit kExactGpMemoryBytes, sparse beyond.
TEST(SparseGp, TheAutoBackendIsExactUntilItsBuffersPassTheBudget) {
  EnvironmentConfig config;
  config.gp.backend = GpBackend::kAuto;
  config.fleet.deployment = Deployment::kRandom;
  EXPECT_EQ(Scenario::Create(config, LoadBuiltinMap("ypacarai").take()).take().config().gp.backend,
            GpBackend::kExact);
  config.fleet.budget = 4000;
  const Scenario big = Scenario::Create(config, testing::OpenLake(240, 240)).take();
  EXPECT_GT(ExactGpMemoryBytes(config.gp, big.map().water_cells().size(), big.sample_capacity()),
            kExactGpMemoryBytes);
  EXPECT_EQ(big.config().gp.backend, GpBackend::kSparse);
  config.gp.backend = GpBackend::kExact;
  EXPECT_EQ(Scenario::Create(config, testing::OpenLake(240, 240)).take().config().gp.backend,
            GpBackend::kExact);
}

}  // namespace
}  // namespace lakewatch
