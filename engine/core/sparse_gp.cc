#include "core/sparse_gp.h"

#include <algorithm>
#include <cmath>

#include "core/status.h"

namespace lakewatch {

namespace {

// A reading's precision is 1 / max(SD^2, this): an exact reading (SD 0) is very
// precise, not infinitely.
constexpr double kMinNoiseVariance = 1e-8;
// K_uu's jitter, relative to s, raised tenfold until the factor exists: a fine lattice
// under a long length-scale makes K_uu nearly singular.
constexpr double kJitters[] = {1e-6, 1e-5, 1e-4, 1e-3, 1e-2};
constexpr int kCellBlock = 1024;  // prediction cells per block of the variance rebuild

double PrecisionOf(const GpSample& s) {
  return 1.0 / std::max(s.noise_variance, kMinNoiseVariance);
}

GpConfig FitterConfig(GpConfig config) {
  config.refit_every = 1;  // SparseGp::Fit keeps the schedule
  config.backend = GpBackend::kExact;
  return config;
}

}  // namespace

SparseGp::SparseGp(const GpConfig& config, int rows, int cols, std::vector<Cell> prediction_cells,
                   int capacity)
    : config_(config),
      rows_(rows),
      cols_(cols),
      prediction_cells_(std::move(prediction_cells)),
      capacity_(capacity),
      fitter_(FitterConfig(config), rows, cols, {}, std::min(64, config.fit_samples)) {
  LW_CHECK(capacity_ > 0);
  LW_CHECK(!prediction_cells_.empty());
  config_.refit_every = std::max(1, config_.refit_every);
  sample_of_cell_.assign(static_cast<size_t>(rows_) * cols_, -1);
  is_touched_.assign(static_cast<size_t>(rows_) * cols_, 0);
  PlaceLattice(config_.inducing_points);
  const int p = static_cast<int>(prediction_cells_.size());
  mean_.setZero(p);
  std_.setZero(p);
  prior_explained_.setZero(p);
  data_term_.setZero(p);
  Reset();
}

void SparseGp::PlaceLattice(int max_points) {
  int r1 = prediction_cells_[0].row, c1 = prediction_cells_[0].col;
  row0_ = r1, col0_ = c1;
  for (const Cell& c : prediction_cells_) {
    row0_ = std::min(row0_, c.row), r1 = std::max(r1, c.row);
    col0_ = std::min(col0_, c.col), c1 = std::max(c1, c.col);
  }
  box_rows_ = r1 - row0_ + 1, box_cols_ = c1 - col0_ + 1;
  // Prefix sums of the prediction cells over the box: a lattice point is kept when a
  // prediction cell lies within `spacing` of it (each cell keeps the points around it).
  Eigen::MatrixXi sum = Eigen::MatrixXi::Zero(box_rows_ + 1, box_cols_ + 1);
  for (const Cell& c : prediction_cells_) sum(c.row - row0_ + 1, c.col - col0_ + 1) = 1;
  for (int r = 1; r <= box_rows_; ++r)
    for (int c = 1; c <= box_cols_; ++c)
      sum(r, c) += sum(r - 1, c) + sum(r, c - 1) - sum(r - 1, c - 1);
  auto any_within = [&](int r, int c, int h) {  // box coordinates
    const int ra = std::max(0, r - h), rb = std::min(box_rows_ - 1, r + h);
    const int ca = std::max(0, c - h), cb = std::min(box_cols_ - 1, c + h);
    return sum(rb + 1, cb + 1) - sum(ra, cb + 1) - sum(rb + 1, ca) + sum(ra, ca) > 0;
  };
  // The smallest spacing whose lattice keeps within max_points, centred on the box.
  for (int h = 1;; ++h) {
    const int off_r = ((box_rows_ - 1) % h) / 2, off_c = ((box_cols_ - 1) % h) / 2;
    const int gr = (box_rows_ - 1 - off_r) / h + 1, gc = (box_cols_ - 1 - off_c) / h + 1;
    std::vector<InducingPoint> points;
    for (int a = 0; a < gr; ++a)
      for (int b = 0; b < gc; ++b)
        if (any_within(off_r + h * a, off_c + h * b, h))
          points.push_back({row0_ + off_r + h * a, col0_ + off_c + h * b, a, b});
    if (static_cast<int>(points.size()) <= max_points || (gr == 1 && gc == 1)) {
      lattice_ = std::move(points);
      spacing_ = h, lattice_rows_ = gr, lattice_cols_ = gc;
      first_row_ = row0_ + off_r, first_col_ = col0_ + off_c;
      return;
    }
  }
}

std::vector<Cell> SparseGp::inducing_cells() const {
  std::vector<Cell> cells;
  for (const InducingPoint& u : lattice_) cells.push_back({u.row, u.col});
  return cells;
}

void SparseGp::Reset() {
  for (const GpSample& s : samples_) {
    const size_t cell = static_cast<size_t>(s.cell.row) * cols_ + s.cell.col;
    sample_of_cell_[cell] = -1;
    is_touched_[cell] = 0;
  }
  samples_.clear();
  applied_precision_.clear();
  applied_weighted_.clear();
  touched_.clear();
  fitter_.Reset();
  stride_ = 1;
  fits_ = 0;
  SetHyperparameters(config_.length_scale_init, config_.output_scale_init);
  built_l_ = built_s_ = -1.0;
  mean_.setZero();
  std_.setConstant(std::sqrt(s_));
}

void SparseGp::Reserve(int capacity) { capacity_ = std::max(capacity_, capacity); }

void SparseGp::SetHyperparameters(double length_scale, double output_scale) {
  l_ = length_scale;
  s_ = output_scale;
  fitter_.SetHyperparameters(l_, s_);
}

int SparseGp::AddSamples(const std::vector<GpSample>& batch) {
  const int first_new = num_samples();
  int entered = 0;
  std::vector<GpSample> to_fitter;
  for (const GpSample& sample : batch) {
    LW_CHECK(sample.cell.row >= 0 && sample.cell.row < rows_ && sample.cell.col >= 0 &&
             sample.cell.col < cols_);
    const size_t cell = static_cast<size_t>(sample.cell.row) * cols_ + sample.cell.col;
    int i = sample_of_cell_[cell];
    if (i >= 0) {
      // The cell has a sample: the reading folds into it (gp_model.h).
      if (!FoldReading(config_.sample_rule, i >= first_new, samples_[i], sample)) continue;
    } else {
      LW_CHECK(num_samples() < capacity_);
      i = num_samples();
      sample_of_cell_[cell] = i;
      samples_.push_back(sample);
      applied_precision_.push_back(0.0);
      applied_weighted_.push_back(0.0);
    }
    if (!is_touched_[cell]) {
      is_touched_[cell] = 1;
      touched_.push_back(i);
    }
    if (i % stride_ == 0) to_fitter.push_back(sample);
    ++entered;
  }
  // The fit sees samples 0, stride, 2 stride, ...; never more than fit_samples of them.
  const int n = num_samples();
  if ((n + stride_ - 1) / stride_ > config_.fit_samples) {
    while ((n + stride_ - 1) / stride_ > config_.fit_samples) stride_ *= 2;
    RebuildFitter();
  } else if (!to_fitter.empty()) {
    ReserveFitter(fitter_.num_samples() + static_cast<int>(to_fitter.size()));
    fitter_.AddSamples(to_fitter);
  }
  return entered;
}

void SparseGp::RebuildFitter() {
  // A fused sample stands for all its readings (gp_model.h), so it is the fitter's as is.
  fitter_.Reset();
  fitter_.SetHyperparameters(l_, s_);
  std::vector<GpSample> kept;
  for (int i = 0; i < num_samples(); i += stride_) kept.push_back(samples_[i]);
  ReserveFitter(static_cast<int>(kept.size()));
  fitter_.AddSamples(kept);
}

void SparseGp::ReserveFitter(int samples) {
  // The fitter's buffers grow by doubling, up to fit_samples, as the samples come.
  if (samples <= fitter_.capacity()) return;
  fitter_.Reserve(std::min(config_.fit_samples, std::max(samples, 2 * fitter_.capacity())));
}

int SparseGp::Fit() {
  if (samples_.empty()) return 0;
  if (fits_++ % config_.refit_every != 0) return 0;
  if (config_.fit == HyperparameterFit::kFixed) return 0;
  const int evaluations = fitter_.Fit();
  l_ = fitter_.length_scale();
  s_ = fitter_.output_scale();
  return evaluations;
}

void SparseGp::KernelToInducing(const Cell& cell, Eigen::Ref<Eigen::VectorXd> v) const {
  const double c = -0.5 / (built_l_ * built_l_);
  for (size_t j = 0; j < lattice_.size(); ++j) {
    const double dr = cell.row - lattice_[j].row, dc = cell.col - lattice_[j].col;
    v[static_cast<Eigen::Index>(j)] = built_s_ * std::exp(c * (dr * dr + dc * dc));
  }
}

void SparseGp::ProjectToCells(const Eigen::VectorXd& w, Eigen::VectorXd& out) {
  // k_u(x)^T w = s sum_ab Er(r, a) W(a, b) Ec(c, b) = s (Er W Ec^T)(r, c), W the lattice
  // with w at its points and 0 elsewhere.
  lattice_grid_.setZero();
  for (size_t j = 0; j < lattice_.size(); ++j)
    lattice_grid_(lattice_[j].a, lattice_[j].b) = w[static_cast<Eigen::Index>(j)];
  half_.noalias() = er_ * lattice_grid_;
  box_grid_.noalias() = half_ * ec_.transpose();
  for (size_t i = 0; i < prediction_cells_.size(); ++i) {
    const Cell& c = prediction_cells_[i];
    out[static_cast<Eigen::Index>(i)] = built_s_ * box_grid_(c.row - row0_, c.col - col0_);
  }
}

void SparseGp::Rebuild() {
  built_l_ = l_, built_s_ = s_;
  const Eigen::Index m = static_cast<Eigen::Index>(lattice_.size());
  const double c = -0.5 / (l_ * l_);
  er_.resize(box_rows_, lattice_rows_);
  ec_.resize(box_cols_, lattice_cols_);
  for (int r = 0; r < box_rows_; ++r)
    for (int a = 0; a < lattice_rows_; ++a) {
      const double d = row0_ + r - (first_row_ + spacing_ * a);
      er_(r, a) = std::exp(c * d * d);
    }
  for (int q = 0; q < box_cols_; ++q)
    for (int b = 0; b < lattice_cols_; ++b) {
      const double d = col0_ + q - (first_col_ + spacing_ * b);
      ec_(q, b) = std::exp(c * d * d);
    }
  lattice_grid_.setZero(lattice_rows_, lattice_cols_);
  v_.resize(m);
  w_.resize(m);
  projected_.resize(static_cast<Eigen::Index>(prediction_cells_.size()));

  // K_uu + jitter, factored.
  Eigen::MatrixXd kuu(m, m);
  for (Eigen::Index j = 0; j < m; ++j)
    KernelToInducing({lattice_[j].row, lattice_[j].col}, kuu.col(j));
  for (double relative : kJitters) {
    jitter_ = relative * s_;
    Eigen::MatrixXd k = kuu;
    k.diagonal().array() += jitter_;
    kuu_.compute(k);
    if (kuu_.info() == Eigen::Success) break;
  }
  LW_CHECK(kuu_.info() == Eigen::Success && "K_uu not positive definite even with jitter");

  // A = K_uu + V V^T with V's columns sqrt(c_i) k_u(x_i); b = sum_i c_i y_i k_u(x_i).
  const int n = num_samples();
  Eigen::MatrixXd a = kuu_.reconstructedMatrix();
  b_.setZero(m);
  Eigen::MatrixXd v(m, std::min(n, kCellBlock));
  for (int first = 0; first < n; first += kCellBlock) {
    const int count = std::min(kCellBlock, n - first);
    for (int k = 0; k < count; ++k) {
      const GpSample& s = samples_[first + k];
      KernelToInducing(s.cell, v.col(k));
      const double precision = PrecisionOf(s);
      b_ += (precision * s.y) * v.col(k);
      v.col(k) *= std::sqrt(precision);
      applied_precision_[first + k] = precision;
      applied_weighted_[first + k] = precision * s.y;
    }
    a.selfadjointView<Eigen::Lower>().rankUpdate(v.leftCols(count));
  }
  a.triangularView<Eigen::StrictlyUpper>() = a.transpose();
  a_.compute(a);
  LW_CHECK(a_.info() == Eigen::Success);
  for (int i : touched_) {
    const GpSample& s = samples_[i];
    is_touched_[static_cast<size_t>(s.cell.row) * cols_ + s.cell.col] = 0;
  }
  touched_.clear();

  // Per cell, |L_uu^-1 k_u|^2 and |L_A^-1 k_u|^2, a block of cells at a time.
  const Eigen::Index p = static_cast<Eigen::Index>(prediction_cells_.size());
  Eigen::MatrixXd block(m, std::min<Eigen::Index>(p, kCellBlock)), solved;
  for (Eigen::Index first = 0; first < p; first += kCellBlock) {
    const Eigen::Index count = std::min<Eigen::Index>(kCellBlock, p - first);
    for (Eigen::Index i = 0; i < count; ++i) {
      const Cell& cell = prediction_cells_[first + i];
      const int r = cell.row - row0_, q = cell.col - col0_;
      for (Eigen::Index j = 0; j < m; ++j)
        block(j, i) = s_ * er_(r, lattice_[j].a) * ec_(q, lattice_[j].b);
    }
    auto k = block.leftCols(count);
    solved = k;
    kuu_.matrixL().solveInPlace(solved);
    prior_explained_.segment(first, count) = solved.colwise().squaredNorm().transpose();
    solved = k;
    a_.matrixL().solveInPlace(solved);
    data_term_.segment(first, count) = solved.colwise().squaredNorm().transpose();
  }
}

void SparseGp::ApplyPending() {
  for (int i : touched_) {
    const GpSample& s = samples_[i];
    is_touched_[static_cast<size_t>(s.cell.row) * cols_ + s.cell.col] = 0;
    const double precision = PrecisionOf(s), weighted = precision * s.y;
    const double dc = precision - applied_precision_[i];
    KernelToInducing(s.cell, v_);
    b_ += (weighted - applied_weighted_[i]) * v_;
    applied_precision_[i] = precision;
    applied_weighted_[i] = weighted;
    if (dc == 0.0) continue;
    // A' = A + dc v v^T:  k^T A'^-1 k = k^T A^-1 k - dc (k^T w)^2 / (1 + dc v^T w), w = A^-1 v.
    w_ = a_.solve(v_);
    const double denominator = 1.0 + dc * v_.dot(w_);
    ProjectToCells(w_, projected_);
    data_term_.array() -= (dc / denominator) * projected_.array().square();
    a_.rankUpdate(v_, dc);
  }
  touched_.clear();
}

void SparseGp::Predict() {
  if (samples_.empty()) {
    mean_.setZero();
    std_.setConstant(std::sqrt(s_));
    return;
  }
  if (l_ != built_l_ || s_ != built_s_)
    Rebuild();
  else
    ApplyPending();
  w_ = a_.solve(b_);
  ProjectToCells(w_, mean_);
  std_ = (built_s_ - prior_explained_.array() + data_term_.array())
             .max(config_.variance_floor)
             .sqrt()
             .matrix();
}

size_t SparseGp::MemoryBytes() const {
  size_t bytes = samples_.capacity() * sizeof(GpSample) +
                 (applied_precision_.capacity() + applied_weighted_.capacity()) * sizeof(double) +
                 sample_of_cell_.capacity() * sizeof(int) + is_touched_.capacity() +
                 lattice_.capacity() * sizeof(InducingPoint) + touched_.capacity() * sizeof(int);
  const Eigen::Index m = static_cast<Eigen::Index>(lattice_.size());
  for (const Eigen::MatrixXd* x : {&er_, &ec_, &lattice_grid_, &box_grid_, &half_})
    bytes += x->size() * sizeof(double);
  bytes += 2 * m * m * sizeof(double);  // the two factors
  for (const Eigen::VectorXd* x :
       {&b_, &prior_explained_, &data_term_, &v_, &w_, &projected_, &mean_, &std_})
    bytes += x->size() * sizeof(double);
  return bytes + fitter_.MemoryBytes();
}

}  // namespace lakewatch
