#include "game/client/cycle_playback.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sparring::client {

CyclePlayback::CyclePlayback(Cycle cycle) : cycle_(std::move(cycle)) {
  const auto& f = cycle_.frames;
  if (f.size() < 2) throw std::invalid_argument("a cycle needs at least 2 frames");
  // The closing frame (a repeat of the first) is not stored: one pass covers the first
  // to last frame's distance plus one frame's worth of it. Measured on the bodies' mean
  // position, straight from the exact states.
  auto centre = [](const WorldState& w) {
    Eigen::Vector3d c(0, 0, 0);
    for (const BodyState& b : w.bodies) c += Eigen::Vector3d(b.position[0], b.position[1], b.position[2]);
    return Eigen::Vector3d(c / static_cast<double>(std::max<size_t>(1, w.bodies.size())));
  };
  const Eigen::Vector3d span = centre(f.back().state) - centre(f.front().state);
  stride_ = Eigen::Vector3d(span.x(), span.y(), 0) * (static_cast<double>(f.size()) / (f.size() - 1));
  update();
}

WorldState CyclePlayback::shifted(int frame, long pass) const {
  WorldState s = cycle_.frames[frame].state;
  const Eigen::Vector3d d = stride_ * static_cast<double>(pass);
  for (BodyState& b : s.bodies)
    for (int k = 0; k < 3; ++k) b.position[k] += d[k];
  return s;
}

void CyclePlayback::advance(double seconds) {
  if (!paused_) time_ += seconds * speed_;
  update();
}

void CyclePlayback::seekFrame(double frame) {
  time_ = frame / cycle_.rateHz;
  update();
}

void CyclePlayback::update() {
  const int n = static_cast<int>(cycle_.frames.size());
  const double frames = time_ * cycle_.rateHz;
  // (a tolerance, so that n frame times summed land on frame n, not a hair before it)
  const long whole = static_cast<long>(std::floor(frames + 1e-9));
  alpha_ = std::max(0.0, frames - whole);
  const long cur = whole + 1;
  frame_ = static_cast<int>(cur % n);
  pass_ = cur / n;
  previous_ = shifted(static_cast<int>(whole % n), whole / n);
  current_ = shifted(frame_, pass_);
}

Eigen::Vector3d CyclePlayback::rootPosition(int body) const {
  const double* a = previous_.bodies.at(body).position;
  const double* b = current_.bodies.at(body).position;
  return Eigen::Vector3d(a[0], a[1], a[2]) * (1 - alpha_) + Eigen::Vector3d(b[0], b[1], b[2]) * alpha_;
}

}  // namespace sparring::client
