#pragma once
#include <CLI/CLI.hpp>

namespace sparring::bench {
// `physics`: our stepping API against a raw ODE loop, capture/restore and clone cost.
void addPhysicsCommand(CLI::App& app);
// `scene`: steps a scene with the reference motion and prints live stats.
void addSceneCommand(CLI::App& app);
// `rates`: how the physics rate trades rollout accuracy for cost.
void addRatesCommand(CLI::App& app);
}  // namespace sparring::bench
