#pragma once
#include <CLI/CLI.hpp>

namespace sparring::bench {
// reach, punch, guard, duel, throughput, sweep: the controller scenarios.
void addControlCommands(CLI::App& app);
}  // namespace sparring::bench
