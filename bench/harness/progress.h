// Progress of a long command, on stderr: done / total, the share, the rate and the time
// left. On a terminal one line redrawn in place (at most 10 times a second); anywhere
// else (a CI log, a file) a plain line at every 10 % and never a carriage return. A
// command that finishes within `delay_s` prints nothing. Thread-safe.
#pragma once

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace semloc::harness {

class Progress {
 public:
  enum class Mode { kAuto, kTerminal, kLines, kOff };  // kAuto: kTerminal when `out` is a tty
  // total 0: unknown (lines then come every 10 s); quiet: nothing at all.
  Progress(std::string what, long total, std::string unit, bool quiet = false, Mode mode = Mode::kAuto,
           std::FILE* out = stderr, double delay_s = 1.0);
  ~Progress();  // Finish()
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Advance(long n = 1);
  void SetTotal(long total);
  // Text after the counts ("loss 0.12"), shown from the next line drawn.
  void SetNote(const std::string& note);
  // Ends the terminal line; a line-mode report says the total and the time taken.
  void Finish();

 private:
  void Draw(bool final);  // with mutex_ held

  std::string what_, unit_, note_;
  long total_ = 0, done_ = 0;
  Mode mode_;
  std::FILE* out_;
  double delay_s_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  int last_decile_ = 0;
  bool drawn_ = false, finished_ = false;
  std::mutex mutex_;
};

}  // namespace semloc::harness
