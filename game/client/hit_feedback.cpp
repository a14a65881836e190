#include "game/client/hit_feedback.h"

#include <algorithm>
#include <cmath>

namespace sparring::client {
namespace {

constexpr double kFlashSeconds = 0.3, kSparkSeconds = 0.45, kShakeSeconds = 0.35, kShakeMeters = 0.025;
constexpr double kTrailHold = 0.5, kTrailDrainPerSecond = 0.35;  // of full health
constexpr int kSparks = 8;

}  // namespace

void HitFeedback::update(const std::vector<HitMark>& recent, const double health[2], double now) {
  // Serials count per session: a lower newest one means another session (practice after a networked match).
  if (!recent.empty() && recent.back().serial < lastSerial_) lastSerial_ = recent.back().serial;
  for (const HitMark& h : recent) {
    if (h.serial <= lastSerial_) continue;
    lastSerial_ = h.serial;
    Effect e;
    e.origin = h.position;
    e.start = now;
    e.strength = std::clamp(4 * h.damage / maxHealth_, 0.2, 1.0);
    std::normal_distribution<double> n(0, 1);
    for (int k = 0; k < kSparks; ++k) {
      Eigen::Vector3d v(n(rng_), n(rng_), std::abs(n(rng_)));
      e.sparkVelocities.push_back(v.normalized() * (0.8 + 1.2 * e.strength));
    }
    effects_.push_back(std::move(e));
    if (effects_.size() > 16) effects_.pop_front();
    const double left = shakeStart_ < 0 ? 0 : shakeStrength_ * std::max(0.0, 1 - (now - shakeStart_) / kShakeSeconds);
    if (left < e.strength) {  // a harder hit takes over the shake
      shakeStart_ = now;
      shakeStrength_ = e.strength;
      shakeDirection_ = Eigen::Vector3d(n(rng_), n(rng_), 0.3 * n(rng_)).normalized();
    }
    const int d = std::clamp(h.defender, 0, 1);
    trailHeldUntil_[d] = now + kTrailHold;
  }
  const double dt = std::max(0.0, now - lastNow_);
  lastNow_ = now;
  for (int c = 0; c < 2; ++c) {
    if (trail_[c] < health[c] || trail_[c] < 0) trail_[c] = health[c];  // healed (a new match) or the first call
    else if (now >= trailHeldUntil_[c]) trail_[c] = std::max(health[c], trail_[c] - kTrailDrainPerSecond * maxHealth_ * dt);
  }
  while (!effects_.empty() && now - effects_.front().start > kSparkSeconds) effects_.pop_front();
}

std::vector<HitFeedback::Spot> HitFeedback::spots(double now) const {
  std::vector<Spot> out;
  for (const Effect& e : effects_) {
    const double age = now - e.start;
    if (age < 0) continue;
    if (age < kFlashSeconds) {
      const double f = age / kFlashSeconds;
      out.push_back({e.origin, float((0.025 + 0.05 * f) * (0.6 + 0.4 * e.strength)), float(1 - f)});
    }
    if (age < kSparkSeconds) {
      const double f = age / kSparkSeconds;
      for (const Eigen::Vector3d& v : e.sparkVelocities) {
        Eigen::Vector3d p = e.origin + v * age;
        p.z() -= 4.9 * age * age;  // sparks fall
        out.push_back({p, float(0.008 * (1 - f) + 0.003), float(1 - f)});
      }
    }
  }
  return out;
}

Eigen::Vector3d HitFeedback::shake(double now) const {
  const double age = now - shakeStart_;
  if (shakeStart_ < 0 || age < 0 || age > kShakeSeconds) return Eigen::Vector3d::Zero();
  const double envelope = 1 - age / kShakeSeconds;
  return shakeDirection_ * (kShakeMeters * shakeStrength_ * envelope * envelope * std::sin(age * 2 * M_PI * 18));
}

}  // namespace sparring::client
