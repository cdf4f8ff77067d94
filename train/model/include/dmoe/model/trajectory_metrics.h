// Open-loop trajectory metrics, in one place for the trainer's validation and
// `dmoe eval-open-loop` (drivemoe-implementation.md §6.1). Torch-free.
//
// A trajectory is H waypoints (x, y), row-major [H][2], 0.1 s apart, with
// traj[0] the current position (§4 "Windowing"), so t seconds is index 10 t
// and exists only when 10 t < H.
//   ADE                  mean Euclidean distance over the H points
//   FDE                  the distance at the last point
//   L2 at t (UniAD)      the distance at index 10 t
//   L2 avg to t (VAD)    the mean distance over indices 1 .. 10 t (the future prefix)
//   "l1"                 mean absolute error over all points and both axes
//   "l2"                 mean squared error over all points and both axes (upstream's mse_loss)
//   "acc thres tau"      share of points whose x and y errors are both < tau (normalized units)
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace dmoe::model {

inline constexpr double kWaypointDt = 0.1;  // Bench2Drive's 10 Hz frames (§4 "Data rate")
// The upstream accuracy thresholds, normalized units (§6.1 table).
inline constexpr std::array<double, 5> kAccuracyThresholds = {0.05, 0.1, 0.2, 0.3, 0.5};

// Per-point Euclidean distances [H] of two [H][2] trajectories of equal size (in float32,
// as torch's norm of float tensors).
std::vector<double> step_distances(std::span<const float> pred, std::span<const float> truth);
double average_displacement(std::span<const double> dist);
double final_displacement(std::span<const double> dist);
// The index of `seconds` (round(seconds / dt)), or -1 when the horizon does not reach it.
int horizon_index(double seconds, int horizon, double dt = kWaypointDt);
double l2_at(std::span<const double> dist, int index);           // UniAD: dist[index]
double l2_prefix_mean(std::span<const double> dist, int index);  // VAD: mean of dist[1..index]
double mean_abs_error(std::span<const float> pred, std::span<const float> truth);
double mean_squared_error(std::span<const float> pred, std::span<const float> truth);
double threshold_accuracy(std::span<const float> pred, std::span<const float> truth, double tau);

// Sums of the per-sample metrics; each average is over samples (every sample
// has H points, so the ADE equals the mean over all points).
class TrajectoryMetrics {
 public:
  explicit TrajectoryMetrics(int horizon) : horizon_(horizon), per_step_(static_cast<std::size_t>(horizon)) {}
  // pred/truth in metres (or normalized units without stats); the normalized
  // pair (may be empty) gives the accuracies at kAccuracyThresholds.
  void add(std::span<const float> pred, std::span<const float> truth, std::span<const float> pred_norm = {},
           std::span<const float> truth_norm = {});
  void merge(const TrajectoryMetrics& other);

  std::int64_t samples() const { return n_; }
  int horizon() const { return horizon_; }
  double ade() const { return mean(ade_); }
  double fde() const { return mean(fde_); }
  double l1() const { return mean(l1_); }
  double mse() const { return mean(mse_); }
  std::optional<double> accuracy(std::size_t threshold) const;  // nullopt without normalized pairs
  // nullopt where the horizon does not reach `seconds` (or no samples).
  std::optional<double> l2_at_seconds(double seconds) const;
  std::optional<double> l2_avg_seconds(double seconds) const;
  std::vector<double> per_step() const;  // mean distance at each index

 private:
  double mean(double sum) const { return n_ > 0 ? sum / static_cast<double>(n_) : 0.0; }
  int horizon_;
  std::int64_t n_ = 0, n_acc_ = 0;
  double ade_ = 0, fde_ = 0, l1_ = 0, mse_ = 0;
  std::vector<double> per_step_;
  std::vector<double> prefix_;  // [H]: sums of l2_prefix_mean(dist, i)
  std::array<double, kAccuracyThresholds.size()> acc_{};
};

}  // namespace dmoe::model
