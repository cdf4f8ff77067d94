// Driving Smoothness ("Comfort(ness)" in the papers; B2D issue #179),
// tools/efficiency_smoothness_benchmark.py (bench2drive-format.md §6.5), from
// <metric_dir>/<save_name>/metric_info.json, quirks included:
//  - dt = 0.1 s hard-coded in the derivatives although frames are 0.05 s apart;
//  - angular_velocity[2] is in deg/s (CARLA) but compared with rad/s bounds;
//  - the yaw rate goes through a 2π "phase unwrap" (numpy.unwrap) first, which
//    changes values whenever a frame-to-frame jump exceeds π (deg/s!);
//  - "yaw acceleration" is the smoothed yaw rate (no derivative), so it is a
//    second, tighter-or-looser yaw-rate bound;
//  - jerk and longitudinal jerk are derivatives of already-smoothed series.
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dmoe/eval/result_file.h"

namespace dmoe::eval {

// Savitzky–Golay filter, polynomial order 2, SciPy mode "interp" (§6.5):
// with h = window/2, outputs h..n-1-h are the least-squares quadratic over
// x[i-h..i+h] evaluated at its centre; the first h outputs come from one
// quadratic fit over x[0..window-1] (evaluated at 0..h-1), the last h from a fit
// over x[n-window..n-1] (evaluated at window-h..window-1). deriv = 1 gives the
// fitted polynomial's derivative divided by `delta`. Requires 3 <= window <= n
// (an even window only when window == n: the only even case of §6.5, n = 4
// or 6, which SciPy >= 1.9 accepts); throws std::invalid_argument otherwise
// (SciPy raises ValueError for window <= polyorder or window > n).
void savgol_interp(std::span<const double> x, int window, int deriv, double delta, std::span<double> out);
std::vector<double> savgol_interp(std::span<const double> x, int window, int deriv, double delta);

// numpy.unwrap(p) with the defaults (discont = π, period = 2π): the same float
// operations (np.mod, the boundary fix, cumsum of the corrections). Equal to
// ω[j] − 2π Σ round((ω[i] − ω[i−1]) / 2π) up to rounding and exact ties.
std::vector<double> unwrap_phase(std::span<const double> p);

// The per-frame inputs of the comfort test (structure of arrays).
struct MetricFrames {
  std::vector<double> acc_x, acc_y;      // acceleration[0..1], m/s², world frame
  std::vector<double> fwd_x, fwd_y;      // forward_vector[0..1]
  std::vector<double> right_x, right_y;  // right_vector[0..1]
  std::vector<double> yaw_rate;          // angular_velocity[2], deg/s (used as rad/s)
  std::size_t size() const { return yaw_rate.size(); }
  void push(double ax, double ay, double fx, double fy, double rx, double ry, double wz);
};

// metric_info.json: an object keyed by step ("0","1",...; insertion order is
// used, as the official script iterates the dict), each with acceleration,
// angular_velocity, forward_vector, right_vector arrays of >= 3 numbers (NaN
// allowed: it makes the segment uncomfortable, as in numpy). Throws
// Error(kNoInput) when missing, Error(kDataErr, file, "<step>.<field>") when bad.
MetricFrames load_metric_info(const std::filesystem::path& path);

// §6.5 bounds (strict inequalities, every frame).
struct ComfortBounds {
  static constexpr double kLonAccMin = -4.05, kLonAccMax = 2.40;  // m/s²
  static constexpr double kLatAccMax = 4.89;                      // |lat| m/s²
  static constexpr double kJerkMax = 8.37;                        // |d|a|/dt|
  static constexpr double kLonJerkMax = 4.13;                     // |d lon/dt|
  static constexpr double kYawAccMax = 1.93;                      // |smoothed yaw rate| (sic)
  static constexpr double kYawRateMax = 0.95;                     // |smoothed yaw rate|
};
inline constexpr int kSmoothWindow = 7;      // w = min(7, m)
inline constexpr double kSmoothDelta = 0.1;  // hard-coded dt (frames are 0.05 s apart)
inline constexpr std::size_t kChunkFrames = 20;

// comfortable(frames[begin, begin+count)). Throws std::invalid_argument when
// count <= 2 (the window would be <= polyorder; SciPy raises ValueError).
bool is_comfortable(const MetricFrames& f, std::size_t begin, std::size_t count);

// Route score: n <= 20 -> 1.0 / 0.0 for the whole route; else the share of
// comfortable chunks of 20 frames, a trailing chunk shorter than 20 dropped.
double route_smoothness(const MetricFrames& f);

struct SmoothnessResult {
  std::optional<double> value;       // mean of the route scores over all records, 0-1
  std::vector<double> route_scores;  // per record (merged order), when computed
  std::size_t frames = 0;
  std::string error;                 // why value is missing
  std::vector<std::string> missing;  // metric_info.json files not found
};

// `records` in merged order; every record needs <dir>/<save_name>/metric_info.json
// (the official script fails on a missing one; here the value is then missing,
// with the list of absent files).
SmoothnessResult compute_smoothness(const std::vector<const RouteRecord*>& records,
                                    const std::filesystem::path& metric_dir);

}  // namespace dmoe::eval
