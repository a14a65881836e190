#pragma once
// What a landed punch looks like on screen: a flash that grows and fades at the
// contact, a few sparks flying out of it, a short camera shake scaled by the damage,
// and behind each health bar the damage just taken, which lingers half a second and
// then drains. Headless (Eigen only): the client draws what this computes, tests
// check it. Time is the caller's wall clock in seconds.
#include <deque>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace sparring::client {

// A punch that landed, as a session reports it (serial counts up per session).
struct HitMark {
  long serial = 0;
  Eigen::Vector3d position{0, 0, 0};
  int defender = 0;
  double damage = 0;  // health points taken
};

class HitFeedback {
 public:
  explicit HitFeedback(double maxHealth, uint64_t seed = 1) : maxHealth_(maxHealth), rng_(seed) {}

  // New hits (serials not seen yet) start their effects; health feeds the trails.
  void update(const std::vector<HitMark>& recent, const double health[2], double now);

  struct Spot {
    Eigen::Vector3d position;
    float radius;
    float heat;  // 1 at the hit, 0 when gone: the colour's blend toward white-hot
  };
  // The flashes and sparks alive at `now`.
  std::vector<Spot> spots(double now) const;
  // The camera's offset now (m): decays over 0.35 s, larger for harder hits.
  Eigen::Vector3d shake(double now) const;
  // The health level the damage trail shows for boxer c (>= its health).
  double trail(int c) const { return trail_[c]; }
  long lastSerial() const { return lastSerial_; }

 private:
  struct Effect {
    Eigen::Vector3d origin;
    std::vector<Eigen::Vector3d> sparkVelocities;
    double start, strength;  // strength: damage as a share of full health, scaled to [0.2, 1]
  };
  double maxHealth_;
  std::mt19937_64 rng_;
  std::deque<Effect> effects_;
  long lastSerial_ = 0;
  double trail_[2] = {-1, -1}, trailHeldUntil_[2] = {0, 0}, lastNow_ = 0;
  double shakeStart_ = -1, shakeStrength_ = 0;
  Eigen::Vector3d shakeDirection_{0, 0, 0};
};

}  // namespace sparring::client
