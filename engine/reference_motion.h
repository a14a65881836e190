#pragma once
// A deterministic, physics-exercising motion for the reference scenes: each DOF
// swings around the ready pose, so the boxers' arms clash and touch. Shared by the
// determinism tests (fixed hash), the physics benchmark and the headless demo.
#include <cstdint>
#include <span>

#include "engine/world.h"

namespace sparring {

// Targets for character c at the given step (radians, within limits).
void referenceTargets(const World& world, int c, uint64_t step, std::span<double> out);

// Applies referenceTargets to every character, then steps once.
void stepReferenceMotion(World& world);

}  // namespace sparring
