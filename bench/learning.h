#pragma once
#include <CLI/CLI.hpp>

namespace sparring::bench {
// `nn`: single-state policy inference and batch-512 update times of the learning core;
// `envsteps`: env steps/s of a lab env through the VectorEnv.
void addLearningCommand(CLI::App& app);
}  // namespace sparring::bench
