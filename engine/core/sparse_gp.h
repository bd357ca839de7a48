// SparseGp: the posterior for lakes beyond the exact GP's memory (docs/implementation-notes.md
// §4, "The sparse backend"): the deterministic training conditional (DTC, the projected
// process of Rasmussen & Williams §8.3.3) with M inducing points u on a square lattice
// over the lake, for the kernel and noise model of gp_surrogate.h:
//
//   A = K_uu + K_uf D^-1 K_fu,   b = K_uf D^-1 y                     (M x M, M)
//   mu(x)  = k_u(x)^T A^-1 b
//   var(x) = s - k_u(x)^T K_uu^-1 k_u(x) + k_u(x)^T A^-1 k_u(x),  clamped >= variance_floor
//
// Memory is O(cells + M^2 + samples M), whatever the samples. A cell's reading only adds
// to A and b: a reading of precision c = 1/SD^2 adds c v v^T and c y v, v = k_u(cell), so
// fusing a cell's readings by precision is exact here too, and the posterior moves by a
// rank-1 update (Sherman-Morrison, w = A^-1 v):
//   k_u(x)^T A'^-1 k_u(x) = k_u(x)^T A^-1 k_u(x) - c (k_u(x)^T w)^2 / (1 + c v^T w),
// O(M^2) plus one pass over the cells a reading. The kernel over the lattice separates,
// k_u(x)^T w = s sum_ab Er(r, a) W(a, b) Ec(c, b), so that pass is two small matrix
// products (rows x Gr x Gc, rows x Gc x cols), never a cells x M matrix.
//
// With an inducing point on every cell (spacing 1) DTC is the exact GP (up to K_uu's
// jitter). The hyperparameters are fitted by the exact GP (gp_surrogate.h) on at most
// GpConfig::fit_samples of the samples, every stride-th in the order they came (the stride
// doubles when they would be more), so the fit sees the whole mission at a bounded cost;
// changing them rebuilds A and the variances, O(samples M^2 + cells M^2).
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "core/cell.h"
#include "core/config.h"
#include "core/gp_model.h"
#include "core/gp_surrogate.h"

namespace lakewatch {

class SparseGp : public GpModel {
 public:
  // As GpSurrogate's; `capacity` only bounds the samples held (GpModel::Reserve).
  SparseGp(const GpConfig& config, int rows, int cols, std::vector<Cell> prediction_cells,
           int capacity);

  void Reset() override;
  void Reserve(int capacity) override;
  int capacity() const override { return capacity_; }
  int AddSamples(const std::vector<GpSample>& batch) override;
  int Fit() override;
  void Predict() override;
  const Eigen::VectorXd& mean() const override { return mean_; }
  const Eigen::VectorXd& stddev() const override { return std_; }
  int num_samples() const override { return static_cast<int>(samples_.size()); }
  const GpSample& sample(int i) const override { return samples_[i]; }
  double length_scale() const override { return l_; }
  double output_scale() const override { return s_; }
  void SetHyperparameters(double length_scale, double output_scale) override;
  size_t MemoryBytes() const override;
  std::unique_ptr<GpModel> Clone() const override { return std::make_unique<SparseGp>(*this); }

  int inducing_points() const { return static_cast<int>(lattice_.size()); }
  int lattice_spacing() const { return spacing_; }
  std::vector<Cell> inducing_cells() const;
  double jitter() const { return jitter_; }  // on K_uu's diagonal, after a Predict
  int fit_sample_count() const { return fitter_.num_samples(); }
  // Forgets A and the variances so the next Predict rebuilds them (tests compare).
  void Invalidate() { built_l_ = -1.0; }

 private:
  struct InducingPoint {
    int row, col;  // the cell it sits on (may be land or just off the lake)
    int a, b;      // its place on the Gr x Gc lattice
  };
  void PlaceLattice(int max_points);
  void Rebuild();
  void ApplyPending();
  // v = k_u(cell) at the built hyperparameters.
  void KernelToInducing(const Cell& cell, Eigen::Ref<Eigen::VectorXd> v) const;
  // out[i] = k_u(cell i)^T w for every prediction cell, through the separable kernel.
  void ProjectToCells(const Eigen::VectorXd& w, Eigen::VectorXd& out);
  void RebuildFitter();
  void ReserveFitter(int samples);

  GpConfig config_;
  int rows_, cols_;
  std::vector<Cell> prediction_cells_;
  int capacity_;

  // Training set, in first-insertion order, one sample per cell (rules of gp_surrogate.h).
  std::vector<GpSample> samples_;
  std::vector<int> sample_of_cell_;  // grid index -> sample index, or -1
  // What A and b hold of each sample (its precision and precision x reading), and the
  // samples changed since: Predict adds the difference.
  std::vector<double> applied_precision_, applied_weighted_;
  std::vector<int> touched_;
  std::vector<char> is_touched_;

  // The lattice over the prediction cells' bounding box, box_rows_ x box_cols_ cells from
  // (row0_, col0_): lattice row a on grid row first_row_ + spacing_ a, column b likewise.
  std::vector<InducingPoint> lattice_;
  int spacing_ = 1, lattice_rows_ = 0, lattice_cols_ = 0, first_row_ = 0, first_col_ = 0;
  int row0_ = 0, col0_ = 0, box_rows_ = 0, box_cols_ = 0;

  double l_ = 5.0, s_ = 0.693;
  double built_l_ = -1.0, built_s_ = -1.0;  // the hyperparameters A and the variances hold
  double jitter_ = 0.0;
  Eigen::MatrixXd er_, ec_;  // box rows x Gr, box cols x Gc: exp(-d^2 / 2l^2)
  Eigen::LLT<Eigen::MatrixXd> kuu_, a_;
  Eigen::VectorXd b_;
  Eigen::VectorXd prior_explained_;  // k_u^T K_uu^-1 k_u per cell
  Eigen::VectorXd data_term_;        // k_u^T A^-1 k_u per cell
  Eigen::MatrixXd lattice_grid_, box_grid_, half_;
  Eigen::VectorXd v_, w_, projected_;

  // The hyperparameter fit: an exact GP on every stride-th sample.
  GpSurrogate fitter_;
  int stride_ = 1;
  int fits_ = 0;

  Eigen::VectorXd mean_, std_;
};

}  // namespace lakewatch
