// GpSurrogate: the exact Gaussian Process that turns noisy readings into the
// contamination map (paper §IV-A, Eqs. 3-5; docs/implementation-notes.md §4).
//
//   prior     f ~ GP(0, k),   k(x, x') = s exp(-|x - x'|^2 / (2 l^2))   x = (row, col) in cells
//   data      y_i = f(x_i) + e_i,  e_i ~ N(0, SD_i^2)  (known per-sample noise, D = diag(SD_i^2))
//   posterior mu(x*)  = k*^T (K + D)^-1 y                                  (Eq. 5)
//             var(x*) = s - k*^T (K + D)^-1 k*, clamped >= variance_floor (latent, no noise)
//
// Training set: one sample per cell. By the reference's rule a new reading replaces the
// stored one only when its variance is strictly lower (two first readings of one cell in
// the same batch keep the later one); by precision (GpConfig::sample_rule) every reading
// of a cell is fused into its sample, exactly. New samples extend the Cholesky factor
// L L^T = K + D in place (buffers preallocated to the episode's capacity), which
// matches a full refit while the hyperparameters stay put.
//
// Hyperparameters (l, s) maximize the log marginal likelihood; the loss is
//   L = [ 0.5 y^T (K+D)^-1 y + 0.5 log|K+D| + 0.5 n log 2 pi ] / n
// with the analytic gradient (Rasmussen & Williams Eq. 5.9)
//   dL/dtheta = 0.5 tr( ((K+D)^-1 - a a^T) dK/dtheta ) / n,   a = (K+D)^-1 y,
//   dK/ds = R,   dK/dl = s R .* d^2 / l^3,   R_ij = exp(-d_ij^2 / (2 l^2)).
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "core/cell.h"
#include "core/config.h"
#include "core/gp_model.h"

namespace lakewatch {

class GpSurrogate : public GpModel {
 public:
  // `prediction_cells`: where mean and std are computed (the map's water cells).
  // `capacity`: the most samples an episode can hold. `rows` x `cols`: the grid.
  GpSurrogate(const GpConfig& config, int rows, int cols, std::vector<Cell> prediction_cells,
              int capacity);

  // Empty training set, hyperparameters at their initial values, fresh optimizer state.
  void Reset() override;

  // Room for `capacity` samples (a vehicle joining a field mission brings its own), the
  // samples, the factor and the fitted state kept as they are; never shrinks.
  void Reserve(int capacity) override;
  int capacity() const override { return capacity_; }

  // Adds one step's readings (docs/implementation-notes.md §4 replacement rules). Returns how many
  // entered.
  int AddSamples(const std::vector<GpSample>& batch) override;

  // Fits the hyperparameters per config.fit; returns the number of loss evaluations.
  int Fit() override;

  // Posterior mean and std of the latent at the prediction cells.
  void Predict() override;
  const Eigen::VectorXd& mean() const override { return mean_; }
  const Eigen::VectorXd& stddev() const override { return std_; }

  int num_samples() const override { return n_; }
  const GpSample& sample(int i) const override { return samples_[i]; }
  double length_scale() const override { return l_; }
  double output_scale() const override { return s_; }
  void SetHyperparameters(double length_scale, double output_scale) override;
  size_t MemoryBytes() const override;
  std::unique_ptr<GpModel> Clone() const override { return std::make_unique<GpSurrogate>(*this); }

  struct LossAndGradient {
    double loss = 0.0;  // NLML / n
    double d_length_scale = 0.0;
    double d_output_scale = 0.0;
  };
  // The loss and its gradient at (l, s), using (and extending) the cached factor.
  LossAndGradient Evaluate(double length_scale, double output_scale);

  // Forgets the cached factor (and the variance solve made with it) so the next use
  // refactors from scratch (tests compare).
  void InvalidateFactor() { factored_ = crossed_ = 0; }

 private:
  void EnsureFactor(double l, double s);
  bool ExtendFactor(double l, double s, double jitter);
  void SolveAlpha();
  int FitReference();
  int FitExact();

  GpConfig config_;
  int rows_, cols_;
  std::vector<Cell> prediction_cells_;
  int capacity_;

  // Training set, in first-insertion order.
  std::vector<GpSample> samples_;
  std::vector<int> sample_of_cell_;  // grid index -> sample index, or -1
  int n_ = 0;
  Eigen::VectorXd y_, noise_;
  Eigen::MatrixXd d2_;  // capacity x capacity squared distances between samples
  // Prediction cells grouped in runs of consecutive columns on one row, so a kernel
  // column k*(., j) is a scaled copy of a slice of a 1-D table (the RBF separates:
  // exp(-(dr^2 + dc^2) / 2l^2) = exp(-dr^2 / 2l^2) exp(-dc^2 / 2l^2)).
  struct Run {
    int first;  // index of the run's first cell among the prediction cells
    int row, col, length;
  };
  std::vector<Run> runs_;
  Eigen::VectorXd row_table_, col_table_;
  Eigen::VectorXd fit_row_table_, fit_col_table_;
  Eigen::MatrixXd mean_grid_, mean_grid_result_, col_kernel_;

  // Cholesky factor of K + D (+ jitter) at (factor_l_, factor_s_); rows [0, factored_) valid.
  Eigen::MatrixXd factor_;
  Eigen::MatrixXd r_;  // R at the factor's length-scale, lower triangle of rows [0, factored_)
  int factored_ = 0;
  double factor_l_ = -1.0, factor_s_ = -1.0, factor_jitter_ = 0.0;
  Eigen::VectorXd alpha_;
  Eigen::MatrixXd work_;                // capacity x capacity: L^-1
  Eigen::MatrixXd inv_;                 // capacity x capacity: (K + D)^-1
  Eigen::MatrixXd cross_;               // prediction cells x capacity: k* then k* L^-T
  Eigen::MatrixXf cross_f_, factor_f_;  // float32 copies for the variance solve
  Eigen::MatrixXf inv_f_, work_f_;      // float32 (K + D)^-1 for the reference fit

  // Hyperparameters and the reference fit's Adam state on (raw l, raw s).
  double l_ = 5.0, s_ = 0.693;
  double raw_l_ = 0.0, raw_s_ = 0.0;
  double adam_m_[2] = {0, 0}, adam_v_[2] = {0, 0};
  int adam_t_ = 0;

  Eigen::VectorXd mean_, std_;
  // The variance solve X = K* L^-T (cross_, cross_f_): columns [0, crossed_) hold for the
  // factor at (cross_l_, cross_s_, cross_jitter_); norms_ (norms_f_) sums the squares of
  // columns [0, summed_).
  int crossed_ = 0, summed_ = 0;
  double cross_l_ = -1.0, cross_s_ = -1.0, cross_jitter_ = -1.0;
  Eigen::VectorXd norms_;
  Eigen::VectorXf norms_f_;
  int fits_ = 0;  // Fit calls since Reset (GpConfig::refit_every)
};

}  // namespace lakewatch
