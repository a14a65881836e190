#include "controllers/locomotion/cycle_search.h"

#include <algorithm>
#include <cmath>

namespace sparring {

namespace {

double rms(double sum, size_t n) { return std::sqrt(sum / std::max<size_t>(1, n)); }

// The three measures of how far apart two frames are.
struct Change {
  double angle = 0, spin = 0, effector = 0;
};

Change change(const CycleFrame& a, const CycleFrame& b) {
  double angle = 0, spin = 0, effector = 0;
  for (size_t k = 0; k < a.boneRotation.size(); ++k) {
    angle += std::pow(a.boneRotation[k].angularDistance(b.boneRotation[k]), 2);
    spin += (a.boneAngularVelocity[k] - b.boneAngularVelocity[k]).squaredNorm();
  }
  for (size_t k = 0; k < a.effectorPosition.size(); ++k) effector += (a.effectorPosition[k] - b.effectorPosition[k]).squaredNorm();
  return {rms(angle, a.boneRotation.size()), rms(spin, a.boneRotation.size()), rms(effector, a.effectorPosition.size())};
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

CycleCut bestClosure(const std::vector<CycleFrame>& frames, int minFrames, int maxFrames) {
  CycleCut best;
  const int n = static_cast<int>(frames.size());
  if (n < minFrames + 1) return best;
  std::vector<double> angles, spins, effectors;
  for (int k = 0; k + 1 < n; ++k) {
    const Change c = change(frames[k], frames[k + 1]);
    angles.push_back(c.angle), spins.push_back(c.spin), effectors.push_back(c.effector);
  }
  const double stepAngle = std::max(1e-9, median(angles)), stepSpin = std::max(1e-9, median(spins)),
               stepEffector = std::max(1e-9, median(effectors));
  for (int start = 0; start + minFrames < n; ++start)
    for (int length = minFrames; length <= maxFrames && start + length < n; ++length) {
      const Change c = change(frames[start], frames[start + length]);
      const double ratio = (c.angle / stepAngle + c.spin / stepSpin + c.effector / stepEffector) / 3;
      if (ratio < best.ratio) best = {start, length, ratio};
    }
  return best;
}

ClosedCycleSearch::ClosedCycleSearch(const World& world, int character, CycleSearchOptions settings)
    : framer_(world, character), settings_(settings) {
  best_ = framer_.cycle();  // the character's counts, no frames
}

void ClosedCycleSearch::restart() {
  frames_.clear();
  sinceSearch_ = 0;
}

bool ClosedCycleSearch::add(const World& world) {
  if (complete_) return true;
  CycleFrame f = framer_.frame(world);
  if (!frames_.empty()) {  // the released smoothing of the effectors' velocities
    const CycleFrame& last = frames_.back();
    for (size_t e = 0; e < f.effectorPosition.size(); ++e)
      f.effectorVelocity[e] = 0.3 * last.effectorVelocity[e] + 0.7 * (f.effectorPosition[e] - last.effectorPosition[e]);
  }
  frames_.push_back(std::move(f));
  if (static_cast<int>(frames_.size()) > settings_.windowFrames) frames_.pop_front();
  if (++sinceSearch_ >= settings_.searchEvery && static_cast<int>(frames_.size()) > 2 * settings_.minFrames) {
    sinceSearch_ = 0;
    search();
  }
  return complete_;
}

void ClosedCycleSearch::search() {
  const std::vector<CycleFrame> window(frames_.begin(), frames_.end());
  const CycleCut cut = bestClosure(window, settings_.minFrames, settings_.maxFrames);
  if (cut.start < 0 || cut.ratio >= bestRatio_) return;
  bestRatio_ = cut.ratio;
  best_.frames.assign(window.begin() + cut.start, window.begin() + cut.start + cut.length);
  const Eigen::Vector2d origin = best_.frames.front().com.head<2>();
  for (CycleFrame& frame : best_.frames) frame.com.head<2>() -= origin;  // relative to the first frame, as cycle.json keeps it
  complete_ = bestRatio_ <= settings_.acceptRatio;
}

}  // namespace sparring
