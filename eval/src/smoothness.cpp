#include "dmoe/eval/smoothness.h"

#include <fmt/format.h>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <system_error>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/json.h"

namespace dmoe::eval {
namespace {

// Linear weights of a least-squares quadratic over abscissae 0..w-1, evaluated
// (deriv 0) or differentiated (deriv 1, per sample) at abscissa p. Built from
// the orthogonal polynomials of the centred abscissae u = t - (w-1)/2:
// P0 = 1, P1 = u, P2 = u² - S2/w.
void quad_weights(int w, double p, int deriv, double* c) {
  const double centre = (w - 1) / 2.0;
  double s2 = 0, s4 = 0;
  for (int k = 0; k < w; ++k) {
    const double u = k - centre;
    s2 += u * u;
  }
  const double m2 = s2 / w;
  for (int k = 0; k < w; ++k) {
    const double q = (k - centre) * (k - centre) - m2;
    s4 += q * q;
  }
  const double u0 = p - centre;
  const double q0 = u0 * u0 - m2;
  for (int k = 0; k < w; ++k) {
    const double u = k - centre;
    const double q = u * u - m2;
    c[k] = deriv == 0 ? 1.0 / w + u0 * u / s2 + q0 * q / s4 : u / s2 + 2 * u0 * q / s4;
  }
}

// SciPy's alignment of an even window inside a longer signal is not part of
// §6.5 (even windows only arise as w = n); refuse it rather than guess.
bool w_even_needs_full(int window, std::size_t n) {
  return window % 2 == 0 && static_cast<std::size_t>(window) != n;
}

}  // namespace

void savgol_interp(std::span<const double> x, int window, int deriv, double delta, std::span<double> out) {
  const std::size_t n = x.size();
  if (window < 3 || static_cast<std::size_t>(window) > n)
    throw std::invalid_argument(
        fmt::format("savgol: window {} must be in 3..{} (polyorder 2 < window <= n)", window, n));
  if (w_even_needs_full(window, n))
    throw std::invalid_argument(
        fmt::format("savgol: an even window ({}) is only supported when it spans all {} samples", window, n));
  if (deriv != 0 && deriv != 1) throw std::invalid_argument("savgol: deriv must be 0 or 1");
  if (out.size() != n) throw std::invalid_argument("savgol: output size differs from input size");
  const int w = window;
  const int h = w / 2;
  const double scale = deriv == 1 ? 1.0 / delta : 1.0;
  double c[64];
  if (w > 64) throw std::invalid_argument("savgol: window too large");
  // Interior: the centred least-squares fit (odd w). An even w only occurs
  // with w == n in §6.5 (n = 4 or 6), where the interior is empty.
  quad_weights(w, h, deriv, c);
  for (std::size_t i = static_cast<std::size_t>(h); i + static_cast<std::size_t>(h) < n; ++i) {
    const double* xs = x.data() + (i - static_cast<std::size_t>(h));
    double acc = 0;
    for (int k = 0; k < w; ++k) acc += c[k] * xs[k];
    out[i] = acc * scale;
  }
  // Edges: one polyfit over the first / last w samples (_fit_edges_polyfit).
  for (int p = 0; p < h; ++p) {
    quad_weights(w, p, deriv, c);
    double acc = 0;
    for (int k = 0; k < w; ++k) acc += c[k] * x[static_cast<std::size_t>(k)];
    out[static_cast<std::size_t>(p)] = acc * scale;
  }
  const std::size_t start = n - static_cast<std::size_t>(w);
  for (int p = w - h; p < w; ++p) {
    quad_weights(w, p, deriv, c);
    double acc = 0;
    for (int k = 0; k < w; ++k) acc += c[k] * x[start + static_cast<std::size_t>(k)];
    out[start + static_cast<std::size_t>(p)] = acc * scale;
  }
}

std::vector<double> savgol_interp(std::span<const double> x, int window, int deriv, double delta) {
  std::vector<double> out(x.size());
  savgol_interp(x, window, deriv, delta, out);
  return out;
}

namespace {
// np.mod for floats (npy_divmod): fmod, shifted into the divisor's sign.
double np_mod(double a, double b) {
  double m = std::fmod(a, b);
  if (m != 0) {
    if ((b < 0) != (m < 0)) m += b;
  } else {
    m = std::copysign(0.0, b);
  }
  return m;
}
}  // namespace

std::vector<double> unwrap_phase(std::span<const double> p) {
  std::vector<double> up(p.begin(), p.end());
  constexpr double period = 2 * std::numbers::pi;  // 2*np.pi
  constexpr double high = period / 2, low = -high;
  double correction = 0;  // cumsum of ph_correct
  for (std::size_t j = 1; j < p.size(); ++j) {
    const double dd = p[j] - p[j - 1];
    double ddmod = np_mod(dd - low, period) + low;
    if (ddmod == low && dd > 0) ddmod = high;  // boundary_ambiguous
    double ph = ddmod - dd;
    if (std::fabs(dd) < high) ph = 0;  // discont = period/2
    correction += ph;
    up[j] = p[j] + correction;
  }
  return up;
}

void MetricFrames::push(double ax, double ay, double fx, double fy, double rx, double ry, double wz) {
  acc_x.push_back(ax);
  acc_y.push_back(ay);
  fwd_x.push_back(fx);
  fwd_y.push_back(fy);
  right_x.push_back(rx);
  right_y.push_back(ry);
  yaw_rate.push_back(wz);
}

MetricFrames load_metric_info(const std::filesystem::path& path) {
  const std::string file = path.string();
  const json::Document doc = json::Document::parse(read_file(path), file);
  const json::Value root = doc.root();
  if (!root.is_object()) throw_data_error(file, "", "not a JSON object keyed by step");
  MetricFrames f;
  const std::size_t n = root.size();
  for (auto* v : {&f.acc_x, &f.acc_y, &f.fwd_x, &f.fwd_y, &f.right_x, &f.right_y, &f.yaw_rate}) v->reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const json::Value frame = root.value_at(i);
    const std::string_view step = root.key_at(i);
    if (!frame.is_object()) throw_data_error(file, std::string(step), "not an object");
    auto vec = [&](const char* key, std::size_t need) {
      const json::Value a = frame.find(key);
      const std::string field = fmt::format("{}.{}", step, key);
      if (!a.is_array() || a.size() < need)
        throw_data_error(file, field,
                         a.valid() ? fmt::format("not an array of >= {} numbers", need) : "missing");
      for (std::size_t k = 0; k < need; ++k)
        if (!a.at(k).is_number()) throw_data_error(file, fmt::format("{}[{}]", field, k), "not a number");
      return a;
    };
    const json::Value acc = vec("acceleration", 2), ang = vec("angular_velocity", 3),
                      fwd = vec("forward_vector", 2), right = vec("right_vector", 2);
    f.push(acc.at(0).as_double(), acc.at(1).as_double(), fwd.at(0).as_double(), fwd.at(1).as_double(),
           right.at(0).as_double(), right.at(1).as_double(), ang.at(2).as_double());
  }
  return f;
}

bool is_comfortable(const MetricFrames& f, std::size_t begin, std::size_t count) {
  if (count <= 2)
    throw std::invalid_argument(
        fmt::format("segment of {} frames: the Savitzky-Golay window would be <= polyorder 2 "
                    "(SciPy raises ValueError)",
                    count));
  const int w = static_cast<int>(std::min<std::size_t>(kSmoothWindow, count));
  std::vector<double> lon(count), lat(count), mag(count), yaw(count);
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t i = begin + k;
    const double ax = f.acc_x[i], ay = f.acc_y[i];
    lon[k] = ax * f.fwd_x[i] + ay * f.fwd_y[i];  // (a_xy * f).sum(axis=1)
    lat[k] = ax * f.right_x[i] + ay * f.right_y[i];
    mag[k] = std::sqrt(ax * ax + ay * ay);  // np.linalg.norm(axis=1)
    yaw[k] = f.yaw_rate[i];                 // deg/s, used as rad/s (§6.5)
  }
  yaw = unwrap_phase(yaw);
  const std::vector<double> yaw_s = savgol_interp(yaw, w, 0, kSmoothDelta);  // both "yaw_acc" and "yaw_rate"
  const std::vector<double> lon_s = savgol_interp(lon, w, 0, kSmoothDelta);
  const std::vector<double> lat_s = savgol_interp(lat, w, 0, kSmoothDelta);
  const std::vector<double> mag_s = savgol_interp(mag, w, 0, kSmoothDelta);
  const std::vector<double> jerk = savgol_interp(mag_s, w, 1, kSmoothDelta);
  const std::vector<double> lon_jerk = savgol_interp(lon_s, w, 1, kSmoothDelta);
  using B = ComfortBounds;
  for (std::size_t k = 0; k < count; ++k) {
    // Written so that NaN fails every test, as numpy's comparisons do.
    const bool ok = B::kLonAccMin < lon_s[k] && lon_s[k] < B::kLonAccMax && -B::kLatAccMax < lat_s[k] &&
                    lat_s[k] < B::kLatAccMax && std::fabs(jerk[k]) < B::kJerkMax &&
                    std::fabs(lon_jerk[k]) < B::kLonJerkMax && std::fabs(yaw_s[k]) < B::kYawAccMax &&
                    std::fabs(yaw_s[k]) < B::kYawRateMax;
    if (!ok) return false;
  }
  return true;
}

double route_smoothness(const MetricFrames& f) {
  const std::size_t n = f.size();
  if (n <= kChunkFrames) return is_comfortable(f, 0, n) ? 1.0 : 0.0;
  const std::size_t chunks = n / kChunkFrames;  // a trailing partial chunk is dropped
  std::size_t good = 0;
  for (std::size_t c = 0; c < chunks; ++c) good += is_comfortable(f, c * kChunkFrames, kChunkFrames) ? 1 : 0;
  return static_cast<double>(good) / static_cast<double>(chunks);
}

SmoothnessResult compute_smoothness(const std::vector<const RouteRecord*>& records,
                                    const std::filesystem::path& metric_dir) {
  SmoothnessResult res;
  std::error_code ec;
  if (!std::filesystem::is_directory(metric_dir, ec))
    throw_no_input(metric_dir.string(), "--metric-info: not a folder");
  std::vector<std::filesystem::path> paths;
  paths.reserve(records.size());
  for (const RouteRecord* r : records) {
    if (r->save_name.empty()) {
      res.missing.push_back(fmt::format("{} (record without save_name)", r->route_id));
      continue;
    }
    std::filesystem::path p = metric_dir / std::string(r->save_name) / "metric_info.json";
    if (!std::filesystem::is_regular_file(p, ec)) res.missing.push_back(p.string());
    paths.push_back(std::move(p));
  }
  if (!res.missing.empty()) {
    res.error = fmt::format("{} of {} records have no metric_info.json (first: {})", res.missing.size(),
                            records.size(), res.missing.front());
    return res;
  }
  double sum = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const MetricFrames f = load_metric_info(paths[i]);
    res.frames += f.size();
    double s = 0;
    try {
      s = route_smoothness(f);
    } catch (const std::invalid_argument& e) {
      res.error = fmt::format("{}: {} frames: {}", paths[i].string(), f.size(), e.what());
      res.route_scores.clear();
      return res;
    }
    res.route_scores.push_back(s);
    sum += s;
  }
  if (records.empty()) {
    res.error = "no records";
    return res;
  }
  res.value = sum / static_cast<double>(records.size());
  return res;
}

}  // namespace dmoe::eval
