#include "core/read_ahead.h"

#include <algorithm>

namespace semloc {

ReadAhead::ReadAhead(FrameSource* source, std::function<GroundTruthPose()> truth, int depth)
    : source_(source), truth_of_(std::move(truth)), depth_(static_cast<size_t>(std::max(1, depth))),
      thread_([this] { Read(); }) {}

ReadAhead::~ReadAhead() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void ReadAhead::Read() {
  while (true) {
    Item item;
    bool more = false;
    try {
      more = source_->Next(&item.frame);
      if (more && truth_of_) item.truth = truth_of_();
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
      done_ = true;
      changed_.notify_all();
      return;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    if (!more) {
      done_ = true;
      changed_.notify_all();
      return;
    }
    changed_.wait(lock, [&] { return stop_ || ready_.size() < depth_; });
    if (stop_) return;
    ready_.push_back(std::move(item));
    changed_.notify_all();
  }
}

bool ReadAhead::Next(SensorFrame* frame) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !ready_.empty() || done_; });
  if (!ready_.empty()) {
    *frame = std::move(ready_.front().frame);
    truth_ = ready_.front().truth;
    ready_.pop_front();
    changed_.notify_all();
    return true;
  }
  if (error_) std::rethrow_exception(error_);
  return false;
}

}  // namespace semloc
