#pragma once
// A gait cycle cut where the gait closes best. The released rule (CycleRecorder) stops
// at the first frame whose end effectors are near the first frame's, one of them allowed
// to miss, so its cut can jump at the wrap (the mech fixture's: 6x a median step). Here
// a recording window is searched for the start and length whose last frame leads back
// to the first as smoothly as one step leads to the next, over the whole pose: bone
// orientations, their angular velocities and the end effectors, each measured in
// median frame-to-frame steps of the recording.
#include <deque>
#include <limits>
#include <vector>

#include "controllers/locomotion/cycle.h"

namespace sparring {

struct CycleSearchOptions {
  int minFrames = 10, maxFrames = 90;  // the cycle's length
  int windowFrames = 240;              // frames searched (the newest)
  int searchEvery = 15;                // frames between searches
  double acceptRatio = 1.5;            // done when the closing jump is at most this many median steps
};

struct CycleCut {
  int start = -1, length = 0;
  double ratio = std::numeric_limits<double>::infinity();  // the closing jump in median steps (mean of the three terms)
};

// The window of frames[start .. start + length - 1] whose next frame, frames[start +
// length], is most like frames[start] (so the cycle closes as the gait did).
CycleCut bestClosure(const std::vector<CycleFrame>& frames, int minFrames, int maxFrames);

class ClosedCycleSearch {
 public:
  ClosedCycleSearch(const World& world, int character, CycleSearchOptions settings = {});

  // Records the world's current state; true once a cut closes within acceptRatio.
  bool add(const World& world);
  void restart();  // after a fall: the recording starts over (the best cut so far is kept)
  bool complete() const { return complete_; }
  bool found() const { return !best_.frames.empty(); }
  const Cycle& cycle() const { return best_; }  // the best cut so far
  double bestRatio() const { return bestRatio_; }

 private:
  void search();

  CycleRecorder framer_;
  CycleSearchOptions settings_;
  std::deque<CycleFrame> frames_;
  Cycle best_;
  double bestRatio_ = std::numeric_limits<double>::infinity();
  int sinceSearch_ = 0;
  bool complete_ = false;
};

}  // namespace sparring
