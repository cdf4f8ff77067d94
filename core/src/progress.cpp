#include "dmoe/core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace dmoe {

Progress::Progress(std::string what, std::size_t items, std::size_t units, std::string unit,
                   ProgressMode mode)
    : what_(std::move(what)),
      unit_(std::move(unit)),
      items_(items),
      units_(units),
      tty_(::isatty(STDERR_FILENO) != 0),
      t0_(std::chrono::steady_clock::now()) {
  on_ = mode == ProgressMode::kAlways || (mode == ProgressMode::kAuto && tty_);
}

Progress::~Progress() {
  std::lock_guard<std::mutex> lock(m_);
  // A run stopped early (error, --strict) still ends its redrawn line.
  if (on_ && tty_ && done_items_ > 0 && done_items_ < items_) std::fputc('\n', stderr);
}

std::string Progress::format_eta(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

void Progress::item_done(std::size_t units) {
  std::lock_guard<std::mutex> lock(m_);
  ++done_items_;
  done_units_ += units;
  if (!on_) return;
  const bool last = done_items_ >= items_;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  if (!last && el - last_print_ < (tty_ ? 0.2 : 10.0)) return;
  last_print_ = el;
  print_locked(last);
}

void Progress::print_locked(bool final_line) {
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  const double rate = el > 0 ? static_cast<double>(done_units_) / el : 0.0;
  // ETA from the units when they are known (clips differ in length), else from the items.
  double eta = -1;
  if (units_ > 0 && done_units_ > 0)
    eta = el / static_cast<double>(done_units_) *
          static_cast<double>(units_ > done_units_ ? units_ - done_units_ : 0);
  else if (done_items_ > 0)
    eta = el / static_cast<double>(done_items_) * static_cast<double>(items_ - done_items_);
  std::fprintf(stderr, "%s[%s] %zu/%zu, %zu %s, %.0f %s/s, ETA %s%s", tty_ ? "\r" : "", what_.c_str(),
               done_items_, items_, done_units_, unit_.c_str(), rate, unit_.c_str(), format_eta(eta).c_str(),
               tty_ ? (final_line ? "   \n" : "   ") : "\n");
  std::fflush(stderr);
}

}  // namespace dmoe
