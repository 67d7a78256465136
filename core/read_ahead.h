// A frame source read on a thread of its own, a few frames ahead of its reader: while the
// pipeline weighs frame k, the simulator makes (or the dataset reader parses) frame k+1,
// so a live run uses two cores. The source still runs strictly in order on one thread,
// so the frames -- and every byte a run writes -- are the same as reading it directly.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

#include "core/floor_plan.h"
#include "core/messages.h"

namespace semloc {

class ReadAhead : public FrameSource {
 public:
  // truth: called on the reading thread right after each frame the source gives (the
  // simulator's truth() belongs to its last frame), handed out with that frame.
  // depth: frames held ready at most.
  explicit ReadAhead(FrameSource* source, std::function<GroundTruthPose()> truth = {}, int depth = 4);
  ~ReadAhead() override;  // stops the reading thread and waits for it
  ReadAhead(const ReadAhead&) = delete;
  ReadAhead& operator=(const ReadAhead&) = delete;

  // The source's next frame; an exception the source threw is rethrown here, after the
  // frames it gave before it.
  bool Next(SensorFrame* frame) override;
  // The truth handed out with the frame Next gave last.
  const GroundTruthPose& truth() const { return truth_; }

 private:
  struct Item {
    SensorFrame frame;
    GroundTruthPose truth;
  };
  void Read();

  FrameSource* source_;
  std::function<GroundTruthPose()> truth_of_;
  size_t depth_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Item> ready_;
  bool done_ = false, stop_ = false;
  std::exception_ptr error_;
  GroundTruthPose truth_;
  std::thread thread_;  // last: starts once everything above exists
};

}  // namespace semloc
