// GpModel: what an episode asks of the Gaussian Process that turns readings into the
// contamination map (paper §IV-A, Eqs. 3-5). Two backends answer it, chosen by
// GpConfig::backend:
//   GpSurrogate (gp_surrogate.h)  the exact GP: every sample, memory cells x samples;
//   SparseGp    (sparse_gp.h)     inducing points on a lattice over the lake: memory
//                                 O(cells + M^2), for lakes beyond exact.
// Both keep one sample per cell by GpConfig::sample_rule and fit the hyperparameters on
// GpConfig::refit_every's schedule.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <memory>
#include <vector>

#include "core/cell.h"
#include "core/config.h"

namespace lakewatch {

struct GpSample {
  Cell cell;
  double y = 0.0;               // the (clipped) reading
  double noise_variance = 0.0;  // SD^2 of the sensor that took it
};

// Folds `reading` into `kept`, the sample its cell already has: by precision always
//   v = 1 / (1/v1 + 1/v2),   y = v (y1/v1 + y2/v2)
// (N(y1; f, v1) N(y2; f, v2) = N(y; f, v) times a factor free of f and of the kernel, so
// the posterior and the hyperparameters' optimum are those of both readings); by the
// lowest-variance rule only when its variance is strictly lower, or when `kept` came in
// the same batch (the later reading wins). Returns whether it entered.
bool FoldReading(SampleRule rule, bool kept_from_this_batch, GpSample& kept,
                 const GpSample& reading);

class GpModel {
 public:
  virtual ~GpModel() = default;

  // Empty training set, hyperparameters at their initial values, fresh optimizer state.
  virtual void Reset() = 0;
  // Room for `capacity` samples (a vehicle joining a field mission brings its own), what
  // is held kept as it is; never shrinks.
  virtual void Reserve(int capacity) = 0;
  virtual int capacity() const = 0;
  // Adds one step's readings (docs/implementation-notes.md §4 replacement rules). Returns
  // how many entered.
  virtual int AddSamples(const std::vector<GpSample>& batch) = 0;
  // Fits the hyperparameters per config.fit on the refit schedule; returns the number of
  // loss evaluations.
  virtual int Fit() = 0;
  // Posterior mean and std of the latent at the prediction cells.
  virtual void Predict() = 0;
  virtual const Eigen::VectorXd& mean() const = 0;
  virtual const Eigen::VectorXd& stddev() const = 0;

  virtual int num_samples() const = 0;
  virtual const GpSample& sample(int i) const = 0;
  virtual double length_scale() const = 0;
  virtual double output_scale() const = 0;
  virtual void SetHyperparameters(double length_scale, double output_scale) = 0;
  // Bytes the backend's buffers hold (bench/gp_surrogate_bench.cc reports them).
  virtual size_t MemoryBytes() const = 0;
  virtual std::unique_ptr<GpModel> Clone() const = 0;
};

// A GpModel held by value: a copy is a clone (an Episode is copied to plan ahead).
class GpModelHandle {
 public:
  explicit GpModelHandle(std::unique_ptr<GpModel> model) : model_(std::move(model)) {}
  GpModelHandle(const GpModelHandle& other) : model_(other.model_->Clone()) {}
  GpModelHandle& operator=(const GpModelHandle& other) {
    if (this != &other) model_ = other.model_->Clone();
    return *this;
  }
  GpModelHandle(GpModelHandle&&) = default;
  GpModelHandle& operator=(GpModelHandle&&) = default;
  GpModel* operator->() const { return model_.get(); }
  GpModel& operator*() const { return *model_; }

 private:
  std::unique_ptr<GpModel> model_;
};

// The backend GpConfig::backend names (kAuto must have been resolved: Scenario::Create).
std::unique_ptr<GpModel> MakeGpModel(const GpConfig& config, int rows, int cols,
                                     std::vector<Cell> prediction_cells, int capacity);

// Bytes the exact GP's buffers take for `cells` prediction cells and `capacity` samples
// (Scenario::Create picks the sparse backend where this passes kExactGpMemoryBytes).
size_t ExactGpMemoryBytes(const GpConfig& config, size_t cells, size_t capacity);

}  // namespace lakewatch
