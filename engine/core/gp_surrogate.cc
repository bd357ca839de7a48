#include "core/gp_surrogate.h"

#include <algorithm>
#include <cmath>

#include "core/status.h"

namespace lakewatch {

namespace {

constexpr double kLog2Pi = 1.8378770664093454836;
// GPyTorch's Cholesky retries add these jitters in turn (docs/implementation-notes.md §4).
constexpr double kJitters[] = {0.0, 1e-6, 1e-5, 1e-4, 1e-3};

double Sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }
double Logit(double p) { return std::log(p / (1.0 - p)); }
// softplus(x) = log(1 + e^x), computed without overflow.
double Softplus(double x) { return x > 30 ? x : std::log1p(std::exp(x)); }
double InverseSoftplus(double y) { return y > 30 ? y : std::log(std::expm1(y)); }

constexpr int kBlock = 48;  // below this, the unblocked loops win

// In place: a lower-triangular L becomes L^-1 (LAPACK trtri, recursive):
//   [A 0; B C]^-1 = [A^-1 0; -C^-1 B A^-1  C^-1].            n^3/3 flops
template <typename Matrix>
void InvertLowerInPlace(Eigen::Ref<Matrix> a, Eigen::Ref<Matrix> scratch) {
  using Scalar = typename Matrix::Scalar;
  const Eigen::Index n = a.rows();
  if (n <= kBlock) {
    // Column j from the right: x = -a_jj^-1 L22^-1 l21, L22^-1 already in place.
    for (Eigen::Index j = n - 1; j >= 0; --j) {
      a(j, j) = Scalar(1) / a(j, j);
      const Eigen::Index m = n - 1 - j;
      if (m == 0) continue;
      Eigen::Matrix<Scalar, Eigen::Dynamic, 1, 0, kBlock, 1> x = a.col(j).tail(m);
      a.col(j).tail(m).noalias() =
          a.bottomRightCorner(m, m).template triangularView<Eigen::Lower>() * x;
      a.col(j).tail(m) *= -a(j, j);
    }
    return;
  }
  const Eigen::Index k = n / 2, m = n - k;
  InvertLowerInPlace<Matrix>(a.topLeftCorner(k, k), scratch);
  InvertLowerInPlace<Matrix>(a.bottomRightCorner(m, m), scratch);
  auto tmp = scratch.topLeftCorner(m, k);
  tmp.noalias() =
      a.bottomLeftCorner(m, k) * a.topLeftCorner(k, k).template triangularView<Eigen::Lower>();
  a.bottomLeftCorner(m, k).noalias() =
      -(a.bottomRightCorner(m, m).template triangularView<Eigen::Lower>() * tmp);
}

// In place: a lower-triangular M becomes the lower triangle of M^T M (LAPACK lauum):
//   [P 0; Q R]^T [P 0; Q R] = [P^T P + Q^T Q, .; R^T Q, R^T R].   n^3/3 flops
template <typename Matrix>
void LowerTransposeTimesSelfInPlace(Eigen::Ref<Matrix> a, Eigen::Ref<Matrix> scratch) {
  const Eigen::Index n = a.rows();
  if (n <= kBlock) {
    // Rows top-down: W_ij = sum_{k >= i} a_ki a_kj reads only rows >= i, which are
    // still the original M when row i is written.
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j <= i; ++j)
        a(i, j) = a.col(i).tail(n - i).dot(a.col(j).tail(n - i));
    return;
  }
  const Eigen::Index k = n / 2, m = n - k;
  LowerTransposeTimesSelfInPlace<Matrix>(a.topLeftCorner(k, k), scratch);
  a.topLeftCorner(k, k).template selfadjointView<Eigen::Lower>().rankUpdate(
      a.bottomLeftCorner(m, k).transpose());
  auto tmp = scratch.topLeftCorner(m, k);
  tmp.noalias() = a.bottomRightCorner(m, m).template triangularView<Eigen::Lower>().transpose() *
                  a.bottomLeftCorner(m, k);
  a.bottomLeftCorner(m, k) = tmp;
  LowerTransposeTimesSelfInPlace<Matrix>(a.bottomRightCorner(m, m), scratch);
}

}  // namespace

GpSurrogate::GpSurrogate(const GpConfig& config, int rows, int cols,
                         std::vector<Cell> prediction_cells, int capacity)
    : config_(config),
      rows_(rows),
      cols_(cols),
      prediction_cells_(std::move(prediction_cells)),
      capacity_(capacity) {
  LW_CHECK(capacity_ > 0);
  // refit_every 0 is the map's choice, made by Scenario::Create; unmade, every step.
  config_.refit_every = std::max(1, config_.refit_every);
  const int p = static_cast<int>(prediction_cells_.size());
  samples_.resize(capacity_);
  sample_of_cell_.assign(static_cast<size_t>(rows_) * cols_, -1);
  y_.setZero(capacity_);
  noise_.setZero(capacity_);
  d2_.setZero(capacity_, capacity_);
  for (int i = 0; i < p; ++i) {
    const Cell& c = prediction_cells_[i];
    if (!runs_.empty()) {
      Run& last = runs_.back();
      if (last.row == c.row && last.col + last.length == c.col) {
        ++last.length;
        continue;
      }
    }
    runs_.push_back({i, c.row, c.col, 1});
  }
  row_table_.setZero(2 * rows_ - 1);
  fit_row_table_.setZero(rows_);
  fit_col_table_.setZero(cols_);
  mean_grid_.setZero(rows_, cols_);
  mean_grid_result_.setZero(rows_, cols_);
  col_kernel_.setZero(cols_, cols_);
  col_table_.setZero(2 * cols_ - 1);
  factor_.setZero(capacity_, capacity_);
  r_.setZero(capacity_, capacity_);
  alpha_.setZero(capacity_);
  work_.setZero(capacity_, capacity_);
  inv_.setZero(capacity_, capacity_);
  if (config_.precision == Precision::kFloat64) cross_.setZero(p, capacity_);
  if (config_.precision == Precision::kFloat32) {
    cross_f_.setZero(p, capacity_);
    factor_f_.setZero(capacity_, capacity_);
    inv_f_.setZero(capacity_, capacity_);
    work_f_.setZero(capacity_, capacity_);
  }
  mean_.setZero(p);
  std_.setZero(p);
  norms_.setZero(p);
  norms_f_.setZero(p);
  Reset();
}

void GpSurrogate::Reset() {
  for (int i = 0; i < n_; ++i)
    sample_of_cell_[samples_[i].cell.row * cols_ + samples_[i].cell.col] = -1;
  n_ = 0;
  factored_ = 0;
  crossed_ = 0;
  fits_ = 0;
  SetHyperparameters(config_.length_scale_init, config_.output_scale_init);
  adam_m_[0] = adam_m_[1] = adam_v_[0] = adam_v_[1] = 0.0;
  adam_t_ = 0;
  // The prior: mean 0, std sqrt(s) everywhere.
  mean_.setZero();
  std_.setConstant(std::sqrt(s_));
}

void GpSurrogate::Reserve(int capacity) {
  if (capacity <= capacity_) return;
  const int c = capacity;
  // Every buffer sized by the capacity grows, its used part kept (zeros beyond, as made).
  auto square = [c](Eigen::MatrixXd& m) { m.conservativeResizeLike(Eigen::MatrixXd::Zero(c, c)); };
  auto square_f = [c](Eigen::MatrixXf& m) {
    if (m.size() > 0) m.conservativeResizeLike(Eigen::MatrixXf::Zero(c, c));
  };
  samples_.resize(c);
  y_.conservativeResizeLike(Eigen::VectorXd::Zero(c));
  noise_.conservativeResizeLike(Eigen::VectorXd::Zero(c));
  alpha_.conservativeResizeLike(Eigen::VectorXd::Zero(c));
  for (Eigen::MatrixXd* m : {&d2_, &factor_, &r_, &work_, &inv_}) square(*m);
  for (Eigen::MatrixXf* m : {&factor_f_, &inv_f_, &work_f_}) square_f(*m);
  const Eigen::Index p = static_cast<Eigen::Index>(prediction_cells_.size());
  if (cross_.size() > 0) cross_.conservativeResizeLike(Eigen::MatrixXd::Zero(p, c));
  if (cross_f_.size() > 0) cross_f_.conservativeResizeLike(Eigen::MatrixXf::Zero(p, c));
  capacity_ = c;
}

void GpSurrogate::SetHyperparameters(double length_scale, double output_scale) {
  l_ = length_scale;
  s_ = output_scale;
  const double lo = config_.length_scale_min, hi = config_.length_scale_max;
  raw_l_ = Logit(std::clamp((l_ - lo) / (hi - lo), 1e-12, 1.0 - 1e-12));
  raw_s_ = InverseSoftplus(s_);
}

int GpSurrogate::AddSamples(const std::vector<GpSample>& batch) {
  const int first_new = n_;
  int entered = 0;
  for (const GpSample& sample : batch) {
    LW_CHECK(sample.cell.row >= 0 && sample.cell.row < rows_ && sample.cell.col >= 0 &&
             sample.cell.col < cols_);
    const int cell = sample.cell.row * cols_ + sample.cell.col;
    int i = sample_of_cell_[cell];
    if (i >= 0) {
      // The cell has a sample: the reading folds into it (gp_model.h).
      if (!FoldReading(config_.sample_rule, i >= first_new, samples_[i], sample)) continue;
      y_[i] = samples_[i].y;
      noise_[i] = samples_[i].noise_variance;
      factored_ = std::min(factored_, i);  // rows from i on depend on D_ii
      crossed_ = std::min(crossed_, i);
      ++entered;
      continue;
    }
    LW_CHECK(n_ < capacity_);
    i = n_++;
    sample_of_cell_[cell] = i;
    samples_[i] = sample;
    y_[i] = sample.y;
    noise_[i] = sample.noise_variance;
    for (int j = 0; j <= i; ++j) {
      const double d2 = SquaredDistance(samples_[j].cell, sample.cell);
      d2_(i, j) = d2;
      d2_(j, i) = d2;
    }
    ++entered;
  }
  return entered;
}

bool GpSurrogate::ExtendFactor(double l, double s, double jitter) {
  // Rows [a, n) of the Cholesky factor given rows [0, a):
  //   [L11 0; L21 L22] [L11 0; L21 L22]^T = [K11 K12; K21 K22]
  //   L21 = K21 L11^-T,   L22 L22^T = K22 - L21 L21^T.
  const int a = factored_, n = n_, b = n - a;
  if (b <= 0) return true;
  const double c = -0.5 / (l * l);
  // R on rows [a, n), lower triangle only, column by column, from the separable
  // tables exp(-dr^2 / 2l^2) and exp(-dc^2 / 2l^2) (rows + cols exps, not n^2).
  for (int d = 0; d < rows_; ++d) fit_row_table_[d] = std::exp(c * d * d);
  for (int d = 0; d < cols_; ++d) fit_col_table_[d] = std::exp(c * d * d);
  for (int j = 0; j < n; ++j) {
    const Cell& cj = samples_[j].cell;
    for (int i = std::max(a, j); i < n; ++i) {
      const Cell& ci = samples_[i].cell;
      r_(i, j) =
          fit_row_table_[std::abs(ci.row - cj.row)] * fit_col_table_[std::abs(ci.col - cj.col)];
    }
  }
  auto l21 = factor_.block(a, 0, b, a);
  l21 = s * r_.block(a, 0, b, a);
  if (a > 0) {
    factor_.topLeftCorner(a, a)
        .transpose()
        .triangularView<Eigen::Upper>()
        .solveInPlace<Eigen::OnTheRight>(l21);
  }
  Eigen::Ref<Eigen::MatrixXd> l22 = factor_.block(a, a, b, b);
  l22.template triangularView<Eigen::Lower>() = s * r_.block(a, a, b, b);
  l22.diagonal().array() += noise_.segment(a, b).array() + jitter;
  if (a > 0) l22.template selfadjointView<Eigen::Lower>().rankUpdate(l21, -1.0);
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(l22);
  if (llt.info() != Eigen::Success) return false;
  factored_ = n;
  return true;
}

void GpSurrogate::EnsureFactor(double l, double s) {
  if (l != factor_l_ || s != factor_s_) factored_ = 0;
  if (factored_ == n_) return;
  if (factored_ == 0) factor_jitter_ = 0.0;
  if (ExtendFactor(l, s, factor_jitter_)) {
    factor_l_ = l, factor_s_ = s;
    return;
  }
  // Not positive definite in floating point: refactor from scratch with more jitter.
  for (double jitter : kJitters) {
    if (jitter <= factor_jitter_) continue;
    factored_ = 0;
    if (ExtendFactor(l, s, jitter)) {
      factor_jitter_ = jitter;
      factor_l_ = l, factor_s_ = s;
      return;
    }
  }
  LW_CHECK(false && "GP covariance not positive definite even with jitter 1e-3");
}

void GpSurrogate::SolveAlpha() {
  const int n = n_;
  auto lower = factor_.topLeftCorner(n, n).template triangularView<Eigen::Lower>();
  alpha_.head(n) = y_.head(n);
  lower.solveInPlace(alpha_.head(n));
  lower.transpose().solveInPlace(alpha_.head(n));
}

GpSurrogate::LossAndGradient GpSurrogate::Evaluate(double l, double s) {
  LW_CHECK(n_ > 0);
  const int n = n_;
  EnsureFactor(l, s);
  SolveAlpha();
  const auto a = alpha_.head(n);
  const double log_det = 2.0 * factor_.topLeftCorner(n, n).diagonal().array().log().sum();
  LossAndGradient out;
  out.loss = (0.5 * y_.head(n).dot(a) + 0.5 * log_det + 0.5 * n * kLog2Pi) / n;

  // (K + D)^-1 = L^-T L^-1, lower triangle: invert L, then form M^T M, in place.
  // This is the fit's main cost (2n^3/3); float32 precision does it in float32, as the
  // reference does, except for the exact fit, whose line search needs float64.
  auto inv = inv_.topLeftCorner(n, n);
  if (config_.precision == Precision::kFloat32 && config_.fit != HyperparameterFit::kExact) {
    auto inv_f = inv_f_.topLeftCorner(n, n);
    for (int j = 0; j < n; ++j)
      inv_f.col(j).tail(n - j) = factor_.col(j).segment(j, n - j).cast<float>();
    InvertLowerInPlace<Eigen::MatrixXf>(inv_f, work_f_);
    LowerTransposeTimesSelfInPlace<Eigen::MatrixXf>(inv_f, work_f_);
    for (int j = 0; j < n; ++j) inv.col(j).tail(n - j) = inv_f.col(j).tail(n - j).cast<double>();
  } else {
    inv.template triangularView<Eigen::Lower>() =
        factor_.topLeftCorner(n, n).template triangularView<Eigen::Lower>();
    InvertLowerInPlace<Eigen::MatrixXd>(inv, work_);
    LowerTransposeTimesSelfInPlace<Eigen::MatrixXd>(inv, work_);
  }

  // 0.5 sum_ij (W_ij - a_i a_j) dK_ij over the symmetric matrix, from its lower
  // triangle: each column's strict lower part counts twice, its diagonal once.
  double g_s = 0.0, g_l = 0.0;
  for (int j = 0; j < n; ++j) {
    const int len = n - j;
    const auto m =
        ((inv.col(j).tail(len) - a.tail(len) * a[j]).array() * r_.col(j).segment(j, len).array())
            .eval();
    const double diag = m[0];
    g_s += 2.0 * m.sum() - diag;
    g_l += 2.0 * (m * d2_.col(j).segment(j, len).array()).sum();  // d2 = 0 on the diagonal
  }
  out.d_output_scale = 0.5 * g_s / n;
  out.d_length_scale = 0.5 * g_l * s / (l * l * l) / n;
  return out;
}

int GpSurrogate::Fit() {
  if (n_ == 0) return 0;
  // Every k-th fit refits (k = 1: every one, as the reference); in between the
  // hyperparameters stand, and Predict adds the new samples alone.
  if (fits_++ % config_.refit_every != 0) return 0;
  // A step that refits solves its posterior whole, as it always did (the reference's
  // every-step fit keeps its results to the bit, even where l and s happen not to move).
  if (config_.fit != HyperparameterFit::kFixed) crossed_ = 0;
  switch (config_.fit) {
    case HyperparameterFit::kReference:
      return FitReference();
    case HyperparameterFit::kExact:
      return FitExact();
    case HyperparameterFit::kFixed:
      return 0;
  }
  return 0;
}

int GpSurrogate::FitReference() {
  // Adam (lr 0.1, betas 0.9/0.999, eps 1e-8, PyTorch's update) on
  //   l = l_min + (l_max - l_min) sigmoid(raw_l),   s = softplus(raw_s).
  // Stop after iteration it > 0 when |L_it - L_0| < tol (the reference compares with the
  // first loss of this fit, never the previous one). State carries across fits.
  constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kEps = 1e-8;
  const double span = config_.length_scale_max - config_.length_scale_min;
  double first_loss = 0.0;
  int it = 0;
  for (; it < config_.max_iterations; ++it) {
    const LossAndGradient e = Evaluate(l_, s_);
    const double sig_l = Sigmoid(raw_l_);
    const double grad[2] = {e.d_length_scale * span * sig_l * (1.0 - sig_l),
                            e.d_output_scale * Sigmoid(raw_s_)};
    ++adam_t_;
    const double bc1 = 1.0 - std::pow(kBeta1, adam_t_);
    const double bc2 = 1.0 - std::pow(kBeta2, adam_t_);
    double* raw[2] = {&raw_l_, &raw_s_};
    for (int k = 0; k < 2; ++k) {
      adam_m_[k] = kBeta1 * adam_m_[k] + (1.0 - kBeta1) * grad[k];
      adam_v_[k] = kBeta2 * adam_v_[k] + (1.0 - kBeta2) * grad[k] * grad[k];
      const double denom = std::sqrt(adam_v_[k]) / std::sqrt(bc2) + kEps;
      *raw[k] -= config_.adam_lr / bc1 * adam_m_[k] / denom;
    }
    l_ = config_.length_scale_min + span * Sigmoid(raw_l_);
    s_ = Softplus(raw_s_);
    if (it == 0) {
      first_loss = e.loss;
    } else if (std::abs(e.loss - first_loss) < config_.stop_tolerance) {
      ++it;
      break;
    }
  }
  return it;
}

int GpSurrogate::FitExact() {
  // Projected BFGS on u = (log l, log s) within the bounds, from the current values,
  // with Armijo backtracking; converged when the projected gradient vanishes or the
  // loss stops changing.
  const double lo[2] = {std::log(config_.length_scale_min), std::log(config_.output_scale_min)};
  const double hi[2] = {std::log(config_.length_scale_max), std::log(config_.output_scale_max)};
  auto clamp_u = [&](Eigen::Vector2d u) {
    for (int k = 0; k < 2; ++k) u[k] = std::clamp(u[k], lo[k], hi[k]);
    return u;
  };
  int evaluations = 0;
  auto eval = [&](const Eigen::Vector2d& u, Eigen::Vector2d& g) {
    const double l = std::exp(u[0]), s = std::exp(u[1]);
    const LossAndGradient e = Evaluate(l, s);
    ++evaluations;
    g = {e.d_length_scale * l, e.d_output_scale * s};
    return e.loss;
  };
  Eigen::Vector2d u = clamp_u({std::log(l_), std::log(s_)}), g;
  double f = eval(u, g);
  Eigen::Matrix2d h = Eigen::Matrix2d::Identity();  // inverse Hessian estimate
  for (int it = 0; it < config_.max_iterations; ++it) {
    // Free variables: not pinned at a bound with the gradient pushing outward.
    bool free[2];
    for (int k = 0; k < 2; ++k)
      free[k] = !((u[k] <= lo[k] && g[k] > 0) || (u[k] >= hi[k] && g[k] < 0));
    Eigen::Vector2d pg(free[0] ? g[0] : 0.0, free[1] ? g[1] : 0.0);
    if (pg.lpNorm<Eigen::Infinity>() < 1e-9) break;
    Eigen::Vector2d d = -h * pg;
    for (int k = 0; k < 2; ++k)
      if (!free[k]) d[k] = 0.0;
    if (d.dot(pg) >= 0) d = -pg, h.setIdentity();  // not a descent direction: reset
    double step = 1.0;
    Eigen::Vector2d u_new, g_new;
    double f_new = f;
    bool accepted = false;
    for (int ls = 0; ls < 30; ++ls) {
      u_new = clamp_u(u + step * d);
      f_new = eval(u_new, g_new);
      if (f_new <= f + 1e-4 * pg.dot(u_new - u)) {
        accepted = true;
        break;
      }
      step *= 0.5;
    }
    if (!accepted) break;
    const Eigen::Vector2d sk = u_new - u, yk = g_new - g;
    const double sy = sk.dot(yk);
    if (sy > 1e-12) {
      const double rho = 1.0 / sy;
      const Eigen::Matrix2d i2 = Eigen::Matrix2d::Identity();
      h = (i2 - rho * sk * yk.transpose()) * h * (i2 - rho * yk * sk.transpose()) +
          rho * sk * sk.transpose();
    }
    const double change = std::abs(f - f_new);
    u = u_new, g = g_new, f = f_new;
    if (change < 1e-12 * std::max(1.0, std::abs(f))) break;
  }
  l_ = std::exp(u[0]);
  s_ = std::exp(u[1]);
  SetHyperparameters(l_, s_);
  return evaluations;
}

void GpSurrogate::Predict() {
  const int p = static_cast<int>(prediction_cells_.size());
  if (n_ == 0) {
    mean_.setZero();
    std_.setConstant(std::sqrt(s_));
    return;
  }
  const int n = n_;
  EnsureFactor(l_, s_);
  SolveAlpha();
  const double c = -0.5 / (l_ * l_);
  // Tables of the separable RBF, centred: row_table[rows - 1 + dr] = exp(-dr^2 / 2l^2),
  // col_table[cols - 1 + dc] likewise.
  for (int d = -(rows_ - 1); d < rows_; ++d) row_table_[rows_ - 1 + d] = std::exp(c * d * d);
  for (int d = -(cols_ - 1); d < cols_; ++d) col_table_[cols_ - 1 + d] = std::exp(c * d * d);

  // Mean, through the separable kernel:
  //   mu(r, c) = sum_j s Er(r - r_j) Ec(c - c_j) a_j = sum_c' B(r, c') Ec(c - c'),
  //   B(r, c') = sum_{j : c_j = c'} s a_j Er(r - r_j),
  // a (rows x cols) x (cols x cols) product instead of a (cells x n) one.
  mean_grid_.setZero();
  for (int j = 0; j < n; ++j) {
    const Cell& at = samples_[j].cell;
    mean_grid_.col(at.col) += (s_ * alpha_[j]) * row_table_.segment(rows_ - 1 - at.row, rows_);
  }
  for (int c1 = 0; c1 < cols_; ++c1)
    col_kernel_.col(c1) = col_table_.segment(cols_ - 1 - c1, cols_);
  mean_grid_result_.noalias() = mean_grid_ * col_kernel_;
  for (int i = 0; i < p; ++i)
    mean_[i] = mean_grid_result_(prediction_cells_[i].row, prediction_cells_[i].col);

  // k*(i, j) = s Er(r_i - r_j) Ec(c_i - c_j): each column is a scaled copy of slices of
  // the column table, one per run of consecutive water cells on a row.
  auto fill_cross = [&](auto& kstar, const auto& col_table, int from) {
    for (int j = from; j < n; ++j) {
      const Cell& at = samples_[j].cell;
      for (const Run& run : runs_) {
        const auto scale = static_cast<typename std::decay_t<decltype(col_table)>::Scalar>(
            s_ * row_table_[rows_ - 1 + run.row - at.row]);
        kstar.col(j).segment(run.first, run.length) =
            scale * col_table.segment(cols_ - 1 + run.col - at.col, run.length);
      }
    }
  };
  // k*^T (K+D)^-1 k* = |L^-1 k*|^2, the row norms of X = K* L^-T (X L^T = K*). This solve
  // is most of a step's work; float32 (the reference's precision) halves it. Columns
  // [0, crossed_) of X stand while the factor they were solved with does (the same
  // hyperparameters and jitter, no sample before them changed): with L = [L11 0; L21 L22],
  //   X2 = (K*2 - X1 L21^T) L22^-T,
  // so new samples cost O(m n) each instead of O(m n^2) for all, and their squares are
  // added to the norms kept from before (docs/implementation-notes.md §4).
  if (l_ != cross_l_ || s_ != cross_s_ || factor_jitter_ != cross_jitter_) crossed_ = 0;
  const int a = std::min(crossed_, n), b = n - a;
  // Columns [a, summed_) are solved again: their old squares leave the norms first, before
  // the columns are overwritten with k*.
  auto forget = [&](const auto& kstar, auto& norms) {
    if (a == 0) {
      norms.setZero();
    } else {
      for (int j = a; j < summed_; ++j) norms.array() -= kstar.col(j).array().square();
    }
  };
  auto solve = [&](auto& kstar, const auto& factor, auto& norms) {
    auto x2 = kstar.middleCols(a, b);
    if (a > 0) x2.noalias() -= kstar.leftCols(a) * factor.block(a, 0, b, a).transpose();
    factor.block(a, a, b, b)
        .transpose()
        .template triangularView<Eigen::Upper>()
        .template solveInPlace<Eigen::OnTheRight>(x2);
    // Row norms by columns: the matrix is column-major, so this stays contiguous.
    for (int j = a; j < n; ++j) norms.array() += kstar.col(j).array().square();
  };
  const double floor = config_.variance_floor;
  if (config_.precision == Precision::kFloat32) {
    auto kstar_f = cross_f_.leftCols(n);
    const Eigen::VectorXf col_table_f = col_table_.cast<float>();
    forget(cross_f_, norms_f_);
    fill_cross(kstar_f, col_table_f, a);
    auto factor_f = factor_f_.topLeftCorner(n, n);
    for (int j = 0; j < n; ++j)
      factor_f.col(j).segment(std::max(j, a), n - std::max(j, a)) =
          factor_.col(j).segment(std::max(j, a), n - std::max(j, a)).cast<float>();
    solve(kstar_f, factor_f, norms_f_);
    std_ = (s_ - norms_f_.cast<double>().array()).max(floor).sqrt().matrix();
  } else {
    auto kstar = cross_.leftCols(n);
    forget(cross_, norms_);
    fill_cross(kstar, col_table_, a);
    solve(kstar, factor_.topLeftCorner(n, n), norms_);
    std_ = (s_ - norms_.array()).max(floor).sqrt().matrix();
  }
  crossed_ = summed_ = n;
  cross_l_ = l_, cross_s_ = s_, cross_jitter_ = factor_jitter_;
}

size_t GpSurrogate::MemoryBytes() const {
  size_t bytes = samples_.capacity() * sizeof(GpSample) + sample_of_cell_.capacity() * sizeof(int);
  for (const Eigen::MatrixXd* m :
       {&d2_, &factor_, &r_, &work_, &inv_, &cross_, &mean_grid_, &mean_grid_result_, &col_kernel_})
    bytes += m->size() * sizeof(double);
  for (const Eigen::MatrixXf* m : {&cross_f_, &factor_f_, &inv_f_, &work_f_})
    bytes += m->size() * sizeof(float);
  return bytes;
}

}  // namespace lakewatch
