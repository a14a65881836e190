#include "engine/reference_motion.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace sparring {

void referenceTargets(const World& world, int c, uint64_t step, std::span<double> out) {
  const CharacterDef& cd = world.character(c);
  const double t = static_cast<double>(step) * world.timestep();
  int dof = 0;
  for (const JointDef& j : cd.joints) {
    for (const DofDef& d : j.dofs) {
      const double mid = cd.readyPose[dof];
      const double amplitude = 0.45 * (d.hi - d.lo);
      const double phase = 0.7 * dof + 1.3 * c;
      out[dof] = std::clamp(mid + amplitude * std::sin(2.1 * t + phase), d.lo, d.hi);
      ++dof;
    }
  }
}

void stepReferenceMotion(World& world) {
  thread_local std::vector<double> targets;
  for (int c = 0; c < world.characterCount(); ++c) {
    targets.resize(world.dofCount(c));
    referenceTargets(world, c, world.stepCount(), targets);
    world.setTargets(c, targets);
  }
  world.step();
}

}  // namespace sparring
