#pragma once
// A run's progress on stderr, for the launcher (a distributed run) and `run --inprocess` alike:
// on a terminal one line rewritten in place (at most ten redraws a second, the last one always
// shown), otherwise a plain line every 10% of the run or every 10 s of wall time.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace dronegame {

class ProgressLine {
 public:
  using Clock = std::chrono::steady_clock;
  ProgressLine() : interactive_(::isatty(STDERR_FILENO) == 1), start_(Clock::now()), last_line_(start_) {}
  ~ProgressLine() { End(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// Wall seconds since this line was made.
  double WallSeconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  /// Shows `line`; `done`: the share of the run done (< 0 before it starts), for the plain lines.
  void Show(const std::string& line, double done) {
    const auto now = Clock::now();
    if (interactive_) {
      pending_ = line;
      // (a small run's steps take microseconds: at most ten redraws a second; End shows the last)
      if (open_ && now - last_line_ < std::chrono::milliseconds(100)) return;
      Draw();
      last_line_ = now;
      return;
    }
    if (done >= reported_ + 0.1 - 1e-9 || now - last_line_ > std::chrono::seconds(10)) {
      std::fprintf(stderr, "dronegame: %s\n", line.c_str());
      reported_ = std::max(reported_, std::floor(done * 10.0 + 1e-6) / 10.0);
      last_line_ = now;
    }
  }

  /// Ends a line rewritten in place, showing its last state (before anything else is printed).
  void End() {
    if (!pending_.empty()) Draw();
    if (open_) std::fputc('\n', stderr);
    open_ = false;
  }

 private:
  void Draw() {
    std::fprintf(stderr, "\r%-100s", pending_.c_str());
    pending_.clear();
    open_ = true;
  }

  bool interactive_;
  Clock::time_point start_, last_line_;
  double reported_ = -1.0;
  std::string pending_;  // a line not drawn yet (terminal)
  bool open_ = false;
};

}  // namespace dronegame
