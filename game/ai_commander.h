#pragma once
// Picks commands for a boxer from the scene, like a sparring partner: punch when the
// opponent's head or torso is in reach, guard when a punch is coming, recover to the
// ready stance in between. Seeded; difficulty 0 (slow, inaccurate, rarely guards) to
// 1 (quick, accurate, guards reliably).
#include <random>

#include "game/commander.h"

namespace sparring {

class AiCommander : public Commander {
 public:
  AiCommander(int self, uint64_t seed, double difficulty);

  BoxerCommand decide(const World& world, double tickSeconds) override;
  const BoxerCommand& current() const { return command_; }
  double difficulty() const { return difficulty_; }

 private:
  bool threatened(const World& world) const;

  int self_, opponent_;
  double difficulty_;
  std::mt19937_64 rng_;
  BoxerCommand command_;
  double commandAge_ = 0;   // seconds in the current command
  double cooldown_ = 0.5;   // seconds until the next punch may start
  double reaction_ = 0;     // seconds until the next decision
};

}  // namespace sparring
