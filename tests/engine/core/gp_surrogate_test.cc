#include "core/gp_surrogate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/rng.h"
#include "engine/core/gp_test_samples.h"

namespace lakewatch {
namespace {

using testing::AllCells;
using testing::RandomBatches;

// Float64 throughout, for comparisons at 1e-9 and closed forms.
GpConfig FixedHyperparameters() {
  GpConfig c;
  c.fit = HyperparameterFit::kFixed;
  c.precision = Precision::kFloat64;
  return c;
}

TEST(GpSurrogate, OneSampleClosedForm) {
  // One sample y = 0.5 at (0,0) with noise 0.01, l = 2, s = 1:
  //   mu(x) = k(x) / (1 + 0.01) y,   var(x) = 1 - k(x)^2 / 1.01,   k(x) = exp(-d^2 / 8).
  GpSurrogate gp(FixedHyperparameters(), 1, 3, {{0, 0}, {0, 2}}, 10);
  gp.SetHyperparameters(2.0, 1.0);
  gp.AddSamples({{{0, 0}, 0.5, 0.01}});
  gp.Predict();
  EXPECT_NEAR(gp.mean()[0], 0.5 / 1.01, 1e-14);
  EXPECT_NEAR(gp.mean()[1], 0.30026270282803635, 1e-14);
  EXPECT_NEAR(gp.stddev()[0], 0.09950371902099896, 1e-12);
  EXPECT_NEAR(gp.stddev()[1], 0.7973474333897522, 1e-12);
}

TEST(GpSurrogate, PriorBeforeAnySample) {
  GpSurrogate gp(GpConfig{}, 2, 2, AllCells(2, 2), 4);
  gp.Predict();
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(gp.mean()[i], 0.0);
    EXPECT_NEAR(gp.stddev()[i], std::sqrt(std::log(2.0)), 1e-15);  // sqrt(softplus(0)) = 0.8326
  }
}

TEST(GpSurrogate, IncrementalUpdateEqualsFullRefit) {
  const auto batches = RandomBatches(40, 20, 15, 1);
  GpSurrogate incremental(FixedHyperparameters(), 20, 15, AllCells(20, 15), 200);
  incremental.SetHyperparameters(3.3, 0.05);
  for (const auto& batch : batches) {
    incremental.AddSamples(batch);
    incremental.Predict();  // extends the factor by this batch only
  }
  GpSurrogate full(FixedHyperparameters(), 20, 15, AllCells(20, 15), 200);
  full.SetHyperparameters(3.3, 0.05);
  for (const auto& batch : batches) full.AddSamples(batch);
  full.InvalidateFactor();
  full.Predict();
  ASSERT_EQ(incremental.num_samples(), full.num_samples());
  EXPECT_GT(incremental.num_samples(), 100);
  for (int i = 0; i < incremental.mean().size(); ++i) {
    EXPECT_NEAR(incremental.mean()[i], full.mean()[i], 1e-9);
    EXPECT_NEAR(incremental.stddev()[i], full.stddev()[i], 1e-9);
  }
}

// Growing the capacity midway (a vehicle joins a field mission) keeps the samples and the
// factor: the posterior and a fit go on exactly as in a GP made that large from the start,
// in float64 and in float32 (whose buffers are its own), past the capacity it was made with.
TEST(GpSurrogate, ReserveKeepsTheSamplesAndTheFactor) {
  for (Precision precision : {Precision::kFloat64, Precision::kFloat32}) {
    GpConfig config;  // the reference fit, hyperparameters moving every batch
    config.precision = precision;
    const auto batches = RandomBatches(30, 20, 15, 7);
    GpSurrogate grown(config, 20, 15, AllCells(20, 15), 40),
        large(config, 20, 15, AllCells(20, 15), 200);
    for (size_t k = 0; k < batches.size(); ++k) {
      if (k == 8) {
        EXPECT_GT(grown.num_samples(), 25);  // near its first capacity
        grown.Reserve(200);
        grown.Reserve(100);  // never shrinks
        EXPECT_EQ(grown.capacity(), 200);
      }
      for (GpSurrogate* gp : {&grown, &large}) {
        gp->AddSamples(batches[k]);
        gp->Fit();
        gp->Predict();
      }
      ASSERT_EQ(grown.num_samples(), large.num_samples());
      ASSERT_EQ(grown.length_scale(), large.length_scale()) << "batch " << k;
      for (int i = 0; i < grown.mean().size(); ++i) {
        ASSERT_NEAR(grown.mean()[i], large.mean()[i], 1e-12) << "batch " << k;
        ASSERT_NEAR(grown.stddev()[i], large.stddev()[i], 1e-12) << "batch " << k;
      }
    }
    EXPECT_GT(grown.num_samples(), 40);  // beyond the capacity it was made with
  }
}

// While the hyperparameters stand, the posterior variance is updated by the new samples
// alone (gp_surrogate.h): on random sequences of new, fused and replaced samples, under both
// sample rules, it equals a refit from scratch after every batch to 1e-9 (float64) and to
// float32's precision (float32).
TEST(GpSurrogate, TheIncrementalPosteriorEqualsAFullRefitOnEverySequence) {
  for (SampleRule rule : {SampleRule::kLowestVariance, SampleRule::kPrecision})
    for (Precision precision : {Precision::kFloat64, Precision::kFloat32}) {
      GpConfig config = FixedHyperparameters();
      config.sample_rule = rule;
      config.precision = precision;
      // Few cells, many batches: most batches revisit cells (fused or replaced samples).
      const auto batches = RandomBatches(60, 8, 9, 11);
      GpSurrogate incremental(config, 8, 9, AllCells(8, 9), 72),
          full(config, 8, 9, AllCells(8, 9), 72);
      double worst = 0.0;
      int revisits = 0;
      for (const auto& batch : batches) {
        const int before = incremental.num_samples();
        incremental.AddSamples(batch);
        full.AddSamples(batch);
        revisits += before + static_cast<int>(batch.size()) - incremental.num_samples();
        for (GpSurrogate* gp : {&incremental, &full}) gp->SetHyperparameters(2.5, 0.08);
        incremental.Predict();
        full.InvalidateFactor();
        full.Predict();
        for (int i = 0; i < full.mean().size(); ++i) {
          worst = std::max(worst, std::abs(incremental.stddev()[i] - full.stddev()[i]));
          ASSERT_NEAR(incremental.mean()[i], full.mean()[i], 1e-9);
        }
      }
      EXPECT_GT(revisits, 100);
      EXPECT_LT(worst, precision == Precision::kFloat64 ? 1e-9 : 1e-5)
          << (rule == SampleRule::kPrecision ? "precision" : "lowest variance") << " rule";
    }
}

// Fused by precision, a cell's readings give the posterior of keeping every one of them:
// against a dense GP over all the raw readings (several at a cell), to 1e-9.
TEST(GpSurrogate, ReadingsFusedByPrecisionEqualKeepingEveryReading) {
  GpConfig config = FixedHyperparameters();
  config.sample_rule = SampleRule::kPrecision;
  const int rows = 10, cols = 12;
  const double l = 2.2, s = 0.06;
  GpSurrogate fused(config, rows, cols, AllCells(rows, cols), rows * cols);
  fused.SetHyperparameters(l, s);
  std::vector<GpSample> raw;
  for (const auto& batch : RandomBatches(50, rows, cols, 5)) {
    fused.AddSamples(batch);
    raw.insert(raw.end(), batch.begin(), batch.end());
  }
  fused.Predict();
  ASSERT_LT(fused.num_samples(), static_cast<int>(raw.size()) - 40);  // many cells read twice+
  const int n = static_cast<int>(raw.size());
  Eigen::MatrixXd k(n, n);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    y[i] = raw[i].y;
    for (int j = 0; j < n; ++j)
      k(i, j) = s * std::exp(-SquaredDistance(raw[i].cell, raw[j].cell) / (2 * l * l)) +
                (i == j ? raw[i].noise_variance : 0.0);
  }
  const Eigen::LDLT<Eigen::MatrixXd> solver(k);  // K + D is singular-free: every noise > 0
  const Eigen::VectorXd alpha = solver.solve(y);
  const std::vector<Cell> cells = AllCells(rows, cols);
  for (size_t c = 0; c < cells.size(); ++c) {
    Eigen::VectorXd kstar(n);
    for (int i = 0; i < n; ++i)
      kstar[i] = s * std::exp(-SquaredDistance(cells[c], raw[i].cell) / (2 * l * l));
    const double mean = kstar.dot(alpha);
    const double var = std::max(s - kstar.dot(solver.solve(kstar)), config.variance_floor);
    ASSERT_NEAR(fused.mean()[c], mean, 1e-9) << "cell " << c;
    ASSERT_NEAR(fused.stddev()[c], std::sqrt(var), 1e-9) << "cell " << c;
  }
}

// refit_every k: the hyperparameters move on the 1st, (k+1)-th, ... fit and stand between.
TEST(GpSurrogate, HyperparametersAreRefitEveryKthStep) {
  GpConfig config;
  config.refit_every = 3;
  GpSurrogate gp(config, 20, 15, AllCells(20, 15), 200);
  double before = gp.length_scale();
  int k = 0;
  for (const auto& batch : RandomBatches(9, 20, 15, 3)) {
    gp.AddSamples(batch);
    const int evaluations = gp.Fit();
    gp.Predict();
    if (k % 3 == 0) {
      EXPECT_GT(evaluations, 0) << "fit " << k;
      EXPECT_NE(gp.length_scale(), before) << "fit " << k;
    } else {
      EXPECT_EQ(evaluations, 0) << "fit " << k;
      EXPECT_EQ(gp.length_scale(), before) << "fit " << k;
    }
    before = gp.length_scale();
    ++k;
  }
}

// The loss from an independent dense computation of Rasmussen & Williams Eq. 2.30.
double DenseLoss(const GpSurrogate& gp, double l, double s) {
  const int n = gp.num_samples();
  Eigen::MatrixXd k(n, n);
  Eigen::VectorXd y(n);
  for (int i = 0; i < n; ++i) {
    y[i] = gp.sample(i).y;
    for (int j = 0; j < n; ++j)
      k(i, j) = s * std::exp(-SquaredDistance(gp.sample(i).cell, gp.sample(j).cell) / (2 * l * l)) +
                (i == j ? gp.sample(i).noise_variance : 0.0);
  }
  Eigen::LLT<Eigen::MatrixXd> llt(k);
  const double quad = y.dot(llt.solve(y));
  const double logdet = 2 * Eigen::MatrixXd(llt.matrixL()).diagonal().array().log().sum();
  return (0.5 * quad + 0.5 * logdet + 0.5 * n * std::log(2 * M_PI)) / n;
}

TEST(GpSurrogate, LossMatchesDenseComputation) {
  GpSurrogate gp(FixedHyperparameters(), 20, 15, AllCells(20, 15), 200);
  for (const auto& batch : RandomBatches(10, 20, 15, 2)) gp.AddSamples(batch);
  for (double l : {0.7, 3.0, 12.0})
    for (double s : {0.02, 0.7})
      EXPECT_NEAR(gp.Evaluate(l, s).loss, DenseLoss(gp, l, s), 1e-11) << l << " " << s;
}

TEST(GpSurrogate, LmlGradientMatchesFiniteDifferences) {
  GpSurrogate gp(FixedHyperparameters(), 20, 15, AllCells(20, 15), 200);
  for (const auto& batch : RandomBatches(12, 20, 15, 3)) gp.AddSamples(batch);
  for (double l : {1.5, 4.0, 9.0})
    for (double s : {0.03, 0.4}) {
      const GpSurrogate::LossAndGradient g = gp.Evaluate(l, s);
      const double hl = 1e-6 * l, hs = 1e-6 * s;
      const double fd_l = (gp.Evaluate(l + hl, s).loss - gp.Evaluate(l - hl, s).loss) / (2 * hl);
      const double fd_s = (gp.Evaluate(l, s + hs).loss - gp.Evaluate(l, s - hs).loss) / (2 * hs);
      EXPECT_NEAR(g.d_length_scale, fd_l, 1e-6 * std::max(1.0, std::abs(fd_l))) << l << " " << s;
      EXPECT_NEAR(g.d_output_scale, fd_s, 1e-6 * std::max(1.0, std::abs(fd_s))) << l << " " << s;
    }
}

// Samples as an episode makes them: 4 agents walking 2 cells a step, SDs of combination 1.
std::vector<std::vector<GpSample>> WalkBatches(int steps, uint64_t seed) {
  Rng rng(seed);
  std::vector<Cell> at = {{46, 28}, {46, 31}, {49, 28}, {49, 31}};
  const double sds[4] = {0.007, 0.020, 0.056, 0.091};
  std::vector<std::vector<GpSample>> out;
  for (int t = 0; t < steps; ++t) {
    std::vector<GpSample> batch;
    for (int k = 0; k < 4; ++k) {
      at[k].row =
          std::clamp(at[k].row + 2 * (static_cast<int>(rng.UniformInt(3)) - 1) - (t < 20), 2, 55);
      at[k].col = std::clamp(at[k].col + 2 * (static_cast<int>(rng.UniformInt(3)) - 1), 2, 35);
      batch.push_back({at[k], rng.Uniform(), sds[k] * sds[k]});
    }
    out.push_back(batch);
  }
  return out;
}

TEST(GpSurrogate, Float32PrecisionAgreesWithFloat64) {
  GpConfig f32 = FixedHyperparameters(), f64 = FixedHyperparameters();
  f32.precision = Precision::kFloat32;
  GpSurrogate a(f32, 58, 38, AllCells(58, 38), 400), b(f64, 58, 38, AllCells(58, 38), 400);
  double worst_std = 0.0, worst_grad = 0.0;
  for (const auto& batch : WalkBatches(50, 8)) {
    a.AddSamples(batch);
    b.AddSamples(batch);
    const auto ga = a.Evaluate(4.0, 0.05), gb = b.Evaluate(4.0, 0.05);
    EXPECT_EQ(ga.loss, gb.loss);  // the likelihood itself is always float64
    for (auto [x, y] : {std::pair{ga.d_length_scale, gb.d_length_scale},
                        std::pair{ga.d_output_scale, gb.d_output_scale}})
      worst_grad = std::max(worst_grad, std::abs(x - y) / std::max(1.0, std::abs(y)));
    a.SetHyperparameters(4.0, 0.05);
    b.SetHyperparameters(4.0, 0.05);
    a.Predict();
    b.Predict();
    for (int i = 0; i < a.mean().size(); ++i) {
      EXPECT_EQ(a.mean()[i], b.mean()[i]);  // so is the mean
      worst_std = std::max(worst_std, std::abs(a.stddev()[i] - b.stddev()[i]));
    }
  }
  std::printf("float32 vs float64: worst std difference %.3g, worst relative gradient %.3g\n",
              worst_std, worst_grad);
  EXPECT_LT(worst_std, 1e-4);  // on a prior std of 0.22
  EXPECT_LT(worst_grad, 1e-5);
}

TEST(GpSurrogate, ReplacementRules) {
  GpSurrogate gp(FixedHyperparameters(), 5, 5, AllCells(5, 5), 10);
  EXPECT_EQ(gp.AddSamples({{{1, 1}, 0.3, 0.04}}), 1);
  // Equal variance: discarded. Higher: discarded. Strictly lower: replaces.
  EXPECT_EQ(gp.AddSamples({{{1, 1}, 0.9, 0.04}}), 0);
  EXPECT_EQ(gp.AddSamples({{{1, 1}, 0.9, 0.09}}), 0);
  EXPECT_DOUBLE_EQ(gp.sample(0).y, 0.3);
  EXPECT_EQ(gp.AddSamples({{{1, 1}, 0.7, 0.01}}), 1);
  EXPECT_DOUBLE_EQ(gp.sample(0).y, 0.7);
  EXPECT_EQ(gp.num_samples(), 1);
  // Two first readings of one cell in one batch: the later wins, whatever its variance.
  gp.AddSamples({{{2, 2}, 0.1, 0.0001}, {{2, 2}, 0.2, 0.25}});
  EXPECT_EQ(gp.num_samples(), 2);
  EXPECT_DOUBLE_EQ(gp.sample(1).y, 0.2);
  EXPECT_DOUBLE_EQ(gp.sample(1).noise_variance, 0.25);
}

TEST(GpSurrogate, ReplacementKeepsIncrementalEqualToFull) {
  GpSurrogate a(FixedHyperparameters(), 10, 10, AllCells(10, 10), 50);
  GpSurrogate b(FixedHyperparameters(), 10, 10, AllCells(10, 10), 50);
  const std::vector<std::vector<GpSample>> batches = {
      {{{1, 1}, 0.3, 0.04}, {{5, 5}, 0.6, 0.09}},
      {{{2, 7}, 0.1, 0.01}, {{1, 1}, 0.8, 0.0025}},  // replaces the first sample
      {{{8, 3}, 0.4, 0.16}}};
  for (const auto& batch : batches) {
    a.AddSamples(batch);
    a.Predict();
    b.AddSamples(batch);
  }
  b.InvalidateFactor();
  b.Predict();
  for (int i = 0; i < 100; ++i) {
    EXPECT_NEAR(a.mean()[i], b.mean()[i], 1e-12);
    EXPECT_NEAR(a.stddev()[i], b.stddev()[i], 1e-12);
  }
}

TEST(GpSurrogate, StdNeverGrowsAfterASampleAtFixedHyperparameters) {
  GpSurrogate gp(FixedHyperparameters(), 15, 15, AllCells(15, 15), 200);
  gp.Predict();
  Eigen::VectorXd before = gp.stddev();
  for (const auto& batch : RandomBatches(20, 15, 15, 4)) {
    gp.AddSamples(batch);
    gp.Predict();
    for (int i = 0; i < before.size(); ++i) ASSERT_LE(gp.stddev()[i], before[i] + 1e-12);
    before = gp.stddev();
  }
}

TEST(GpSurrogate, ReferenceFitStopsAgainstTheFirstLoss) {
  GpSurrogate gp(GpConfig{}, 20, 15, AllCells(20, 15), 200);  // float32 gradients, as default
  const auto batches = RandomBatches(30, 20, 15, 5);
  int total = 0, fits = 0, two_step = 0;
  for (const auto& batch : batches) {
    gp.AddSamples(batch);
    const int iterations = gp.Fit();
    EXPECT_GE(iterations, 1);
    EXPECT_LE(iterations, 50);
    total += iterations, ++fits, two_step += iterations == 2;
  }
  EXPECT_GT(two_step, fits / 2);  // most fits stop after 2 Adam steps, as the reference's do
  EXPECT_GE(gp.length_scale(), 0.1);
  EXPECT_LE(gp.length_scale(), 20.0);
  EXPECT_GT(gp.output_scale(), 0.0);
  EXPECT_LT(total, 50 * fits);
  // A reset returns to l = 5, s = softplus(0).
  gp.Reset();
  EXPECT_NEAR(gp.length_scale(), 5.0, 1e-12);
  EXPECT_NEAR(gp.output_scale(), std::log(2.0), 1e-15);
  EXPECT_EQ(gp.num_samples(), 0);
}

TEST(GpSurrogate, ExactFitReachesAStationaryPoint) {
  GpConfig config;
  config.fit = HyperparameterFit::kExact;  // always float64
  config.max_iterations = 200;
  GpSurrogate gp(config, 20, 15, AllCells(20, 15), 200);
  for (const auto& batch : RandomBatches(25, 20, 15, 6)) gp.AddSamples(batch);
  const double start = gp.Evaluate(gp.length_scale(), gp.output_scale()).loss;
  gp.Fit();
  const double l = gp.length_scale(), s = gp.output_scale();
  const GpSurrogate::LossAndGradient e = gp.Evaluate(l, s);
  EXPECT_LT(e.loss, start);
  // Gradient in log-parameters vanishes where the bound is not active.
  if (l > config.length_scale_min * 1.001 && l < config.length_scale_max * 0.999) {
    EXPECT_NEAR(e.d_length_scale * l, 0.0, 1e-6);
  }
  if (s > config.output_scale_min * 1.001 && s < config.output_scale_max * 0.999) {
    EXPECT_NEAR(e.d_output_scale * s, 0.0, 1e-6);
  }
  // No nearby point is better.
  for (double f : {0.97, 1.03}) {
    EXPECT_GE(gp.Evaluate(l * f, s).loss, e.loss - 1e-12);
    EXPECT_GE(gp.Evaluate(l, s * f).loss, e.loss - 1e-12);
  }
}

}  // namespace
}  // namespace lakewatch
