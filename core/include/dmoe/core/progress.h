// A TTY-aware progress line with rate and ETA, shared by every long-running
// subcommand (synth, annotate, dataset build, audit). Thread-safe.
//   on a terminal: one line redrawn with '\r' at most every 0.2 s;
//   otherwise (logs, CI): one line every 10 s, plus the final one.
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

namespace dmoe {

// --progress mode: -1 auto (on when stderr is a terminal), 0 never, 1 always.
enum class ProgressMode : int { kAuto = -1, kNever = 0, kAlways = 1 };

class Progress {
 public:
  // `what` names the task ("annotate"), `items` the count of work items
  // (clips), `units` the finer count the rate is given in (frames, samples)
  // and `unit` its name.
  Progress(std::string what, std::size_t items, std::size_t units, std::string unit, ProgressMode mode);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // One item done with `units` units.
  void item_done(std::size_t units);
  bool enabled() const { return on_; }

  // "H:MM:SS", or "?" for an unknown or absurd estimate.
  static std::string format_eta(double seconds);

 private:
  void print_locked(bool final_line);

  std::string what_, unit_;
  std::size_t items_, units_;
  bool on_, tty_;
  std::chrono::steady_clock::time_point t0_;
  std::mutex m_;
  std::size_t done_items_ = 0, done_units_ = 0;
  double last_print_ = -1e9;
};

}  // namespace dmoe
