#pragma once
// What a networked match's figures are made of, for netmatch and the commitment sweep.
#include <vector>

#include "engine/scene_def.h"
#include "engine/world_state.h"
#include "game/net/net_player.h"

namespace sparring::bench {

double medianMm(const std::vector<double>& meters);

// What a player sees of the opponent: each planned tick's prediction drawn through the
// client's correction smoothing, against the server's state of that tick.
struct SeenFigures {
  std::vector<double> errorMeters;       // the drawn opponent's worst body vs the server's, per drawn tick
  double correctionMetersPerSecond = 0;  // its jumps: what the drawing moves beyond its own velocities
};

SeenFigures whatThePlayerSees(const NetPlayerStats& p, const std::vector<WorldState>& truth, const SceneDef& scene, int player,
                              double tickSeconds, double smoothing);

}  // namespace sparring::bench
