#include "dmoe/model/trajectory_metrics.h"

#include <cmath>

#include "dmoe/core/error.h"

namespace dmoe::model {

namespace {
void check_pair(std::span<const float> a, std::span<const float> b) {
  if (a.size() != b.size() || a.size() % 2 != 0)
    throw Error(ExitCode::kDataErr, "trajectory metrics", "traj",
                "trajectories of " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                    " values (need two equal [H][2] arrays)");
}
}  // namespace

std::vector<double> step_distances(std::span<const float> pred, std::span<const float> truth) {
  check_pair(pred, truth);
  std::vector<double> d(pred.size() / 2);
  // In float32 as torch's norm computes it (the trainer's numbers before this header): the
  // difference, the sum of squares and the root, each rounded to float.
  for (std::size_t i = 0; i < d.size(); ++i) {
    const float dx = pred[2 * i] - truth[2 * i];
    const float dy = pred[2 * i + 1] - truth[2 * i + 1];
    float acc = 0.0f;
    acc += dx * dx;
    acc += dy * dy;
    d[i] = std::sqrt(acc);
  }
  return d;
}

double average_displacement(std::span<const double> dist) {
  double s = 0;
  for (double v : dist) s += v;
  return dist.empty() ? 0.0 : s / static_cast<double>(dist.size());
}

double final_displacement(std::span<const double> dist) { return dist.empty() ? 0.0 : dist.back(); }

int horizon_index(double seconds, int horizon, double dt) {
  const auto idx = static_cast<int>(std::lround(seconds / dt));
  return idx >= 0 && idx < horizon ? idx : -1;
}

double l2_at(std::span<const double> dist, int index) { return dist[static_cast<std::size_t>(index)]; }

double l2_prefix_mean(std::span<const double> dist, int index) {
  if (index < 1) return 0.0;
  double s = 0;
  for (int i = 1; i <= index; ++i) s += dist[static_cast<std::size_t>(i)];
  return s / index;
}

double mean_abs_error(std::span<const float> pred, std::span<const float> truth) {
  check_pair(pred, truth);
  double s = 0;
  for (std::size_t i = 0; i < pred.size(); ++i) s += std::abs(static_cast<double>(pred[i]) - truth[i]);
  return pred.empty() ? 0.0 : s / static_cast<double>(pred.size());
}

double mean_squared_error(std::span<const float> pred, std::span<const float> truth) {
  check_pair(pred, truth);
  double s = 0;
  for (std::size_t i = 0; i < pred.size(); ++i) {
    const double e = static_cast<double>(pred[i]) - truth[i];
    s += e * e;
  }
  return pred.empty() ? 0.0 : s / static_cast<double>(pred.size());
}

double threshold_accuracy(std::span<const float> pred, std::span<const float> truth, double tau) {
  check_pair(pred, truth);
  std::size_t ok = 0;
  for (std::size_t i = 0; i + 1 < pred.size(); i += 2)
    ok += std::abs(static_cast<double>(pred[i]) - truth[i]) < tau &&
          std::abs(static_cast<double>(pred[i + 1]) - truth[i + 1]) < tau;
  return pred.empty() ? 0.0 : static_cast<double>(ok) / static_cast<double>(pred.size() / 2);
}

void TrajectoryMetrics::add(std::span<const float> pred, std::span<const float> truth,
                            std::span<const float> pred_norm, std::span<const float> truth_norm) {
  const std::vector<double> d = step_distances(pred, truth);
  if (static_cast<int>(d.size()) != horizon_)
    throw Error(ExitCode::kDataErr, "trajectory metrics", "horizon",
                std::to_string(d.size()) + " waypoints where the horizon is " + std::to_string(horizon_));
  if (prefix_.empty()) prefix_.assign(d.size(), 0.0);
  ++n_;
  ade_ += average_displacement(d);
  fde_ += final_displacement(d);
  l1_ += mean_abs_error(pred, truth);
  mse_ += mean_squared_error(pred, truth);
  for (std::size_t i = 0; i < d.size(); ++i) {
    per_step_[i] += d[i];
    prefix_[i] += l2_prefix_mean(d, static_cast<int>(i));
  }
  if (!pred_norm.empty()) {
    ++n_acc_;
    for (std::size_t k = 0; k < kAccuracyThresholds.size(); ++k)
      acc_[k] += threshold_accuracy(pred_norm, truth_norm, kAccuracyThresholds[k]);
  }
}

void TrajectoryMetrics::merge(const TrajectoryMetrics& o) {
  if (o.n_ == 0) return;
  if (prefix_.empty()) prefix_.assign(o.prefix_.size(), 0.0);
  n_ += o.n_;
  n_acc_ += o.n_acc_;
  ade_ += o.ade_;
  fde_ += o.fde_;
  l1_ += o.l1_;
  mse_ += o.mse_;
  for (std::size_t i = 0; i < per_step_.size(); ++i) {
    per_step_[i] += o.per_step_[i];
    prefix_[i] += o.prefix_[i];
  }
  for (std::size_t k = 0; k < acc_.size(); ++k) acc_[k] += o.acc_[k];
}

std::optional<double> TrajectoryMetrics::accuracy(std::size_t threshold) const {
  if (n_acc_ == 0 || threshold >= acc_.size()) return std::nullopt;
  return acc_[threshold] / static_cast<double>(n_acc_);
}

std::optional<double> TrajectoryMetrics::l2_at_seconds(double seconds) const {
  const int i = horizon_index(seconds, horizon_);
  if (i < 0 || n_ == 0) return std::nullopt;
  return per_step_[static_cast<std::size_t>(i)] / static_cast<double>(n_);
}

std::optional<double> TrajectoryMetrics::l2_avg_seconds(double seconds) const {
  const int i = horizon_index(seconds, horizon_);
  if (i < 1 || n_ == 0) return std::nullopt;
  return prefix_[static_cast<std::size_t>(i)] / static_cast<double>(n_);
}

std::vector<double> TrajectoryMetrics::per_step() const {
  std::vector<double> out(per_step_.size(), 0.0);
  if (n_ > 0)
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = per_step_[i] / static_cast<double>(n_);
  return out;
}

}  // namespace dmoe::model
