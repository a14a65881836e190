#pragma once
// What the LLC paper's two high-level controllers (trajectory optimization and random
// shooting) share: the episode they solve and how they seed and spread their work.
#include <cstdint>

namespace sparring {

struct HlcEpisode {
  int steps = 0;           // the episode's length in env steps (0: the env's time limit)
  uint64_t seed = 1;       // the controller's own draws; the start is the env's reset(startSeed)
  uint64_t startSeed = 1;
  int threads = 1;         // the result is the same at any count
};

}  // namespace sparring
