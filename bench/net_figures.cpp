#include "bench/net_figures.h"

#include <cmath>

#include "game/net/correction_smoother.h"
#include "game/stats.h"

namespace sparring::bench {

double medianMm(const std::vector<double>& meters) { return meters.empty() ? 0.0 : median(meters) * 1e3; }

SeenFigures whatThePlayerSees(const NetPlayerStats& p, const std::vector<WorldState>& truth, const SceneDef& scene, int player,
                              double tickSeconds, double smoothing) {
  SeenFigures f;
  const size_t redBodies = scene.characters[0].def.bones.size();
  const size_t first = player == 0 ? redBodies : 0, count = player == 0 ? scene.characters[1].def.bones.size() : redBodies;
  CorrectionSmoother smoother(std::max(smoothing, 1e-9));
  WorldState previous;
  uint32_t previousTick = 0;
  double jumps = 0, seconds = 0;
  for (const auto& [tick, predicted] : p.predictions) {
    if (tick >= truth.size()) break;
    const double dt = previous.bodies.empty() ? tickSeconds : (tick - previousTick) * tickSeconds;
    const WorldState shown = smoothing > 0 ? smoother.smooth(predicted, dt) : predicted;
    double error = 0, jump = 0;
    for (size_t b = first; b < first + count && b < shown.bodies.size(); ++b) {
      double e = 0, j = 0;
      for (int k = 0; k < 3; ++k) {
        e += std::pow(shown.bodies[b].position[k] - truth[tick].bodies[b].position[k], 2);
        if (!previous.bodies.empty()) {
          const double heading = previous.bodies[b].position[k] + previous.bodies[b].linearVelocity[k] * dt;
          j += std::pow(shown.bodies[b].position[k] - heading, 2);
        }
      }
      error = std::max(error, std::sqrt(e)), jump = std::max(jump, std::sqrt(j));
    }
    f.errorMeters.push_back(error);
    if (!previous.bodies.empty()) jumps += jump, seconds += dt;
    previous = shown, previousTick = tick;
  }
  f.correctionMetersPerSecond = seconds > 0 ? jumps / seconds : 0;
  return f;
}

}  // namespace sparring::bench
