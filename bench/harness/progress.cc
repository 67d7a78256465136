#include "bench/harness/progress.h"

#include <unistd.h>

#include <cmath>

#include "core/csv.h"

namespace semloc::harness {
namespace {

std::string Duration(double s) {
  std::string t;
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60) AppendF(&t, "%.0f s", s);
  else if (s < 3600) AppendF(&t, "%d min %02d s", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  else AppendF(&t, "%d h %02d min", static_cast<int>(s) / 3600, static_cast<int>(s) / 60 % 60);
  return t;
}

}  // namespace

Progress::Progress(std::string what, long total, std::string unit, bool quiet, Mode mode, std::FILE* out,
                   double delay_s)
    : what_(std::move(what)), unit_(std::move(unit)), total_(total), mode_(mode), out_(out), delay_s_(delay_s) {
  if (quiet) mode_ = Mode::kOff;
  if (mode_ == Mode::kAuto) mode_ = isatty(fileno(out_)) ? Mode::kTerminal : Mode::kLines;
  start_ = last_draw_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { Finish(); }

void Progress::SetNote(const std::string& note) {
  std::lock_guard<std::mutex> lock(mutex_);
  note_ = note;
}

void Progress::SetTotal(long total) {
  std::lock_guard<std::mutex> lock(mutex_);
  total_ = total;
}

void Progress::Advance(long n) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  if (mode_ == Mode::kOff || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (elapsed < delay_s_) return;
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  if (mode_ == Mode::kTerminal) {
    if (since >= 0.1 || !drawn_ || (total_ > 0 && done_ >= total_)) Draw(false);
    return;
  }
  if (total_ > 0) {
    const int decile = static_cast<int>(10 * std::min(done_, total_) / total_);
    if (decile > last_decile_) {
      last_decile_ = decile;
      Draw(false);
    }
  } else if (since >= 10 || !drawn_) {
    Draw(false);
  }
}

void Progress::Draw(bool final) {
  const auto now = std::chrono::steady_clock::now();
  last_draw_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done_ / elapsed : 0;
  std::string line = what_ + ": ";
  if (total_ > 0) {
    AppendF(&line, "%ld/%ld %s (%3.0f %%)", done_, total_, unit_.c_str(), 100.0 * std::min(done_, total_) / total_);
  } else {
    AppendF(&line, "%ld %s", done_, unit_.c_str());
  }
  if (final) {
    line += ", " + Duration(elapsed);
  } else {
    AppendF(&line, rate >= 10 ? ", %.0f %s/s" : ", %.2f %s/s", rate, unit_.c_str());
    if (total_ > 0 && rate > 0) line += ", " + Duration((total_ - done_) / rate) + " left";
  }
  if (!note_.empty()) line += ", " + note_;
  if (mode_ == Mode::kTerminal) {
    std::fprintf(out_, "\r\033[K%s%s", line.c_str(), final ? "\n" : "");
  } else {
    std::fprintf(out_, "%s\n", line.c_str());
  }
  std::fflush(out_);
  drawn_ = true;
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  // Only a report that was started gets its end; a short command stays silent.
  if (mode_ == Mode::kOff || !drawn_) return;
  if (mode_ == Mode::kTerminal || last_decile_ < 10) Draw(true);
}

}  // namespace semloc::harness
