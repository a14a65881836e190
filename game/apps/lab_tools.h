#pragma once
// `sparring-lab grid`, `rollout` and `plot`.
#include <CLI/CLI.hpp>
#include <string>

namespace sparring::lab {

void addGridCommand(CLI::App& app, const std::string& assets);
void addRolloutCommand(CLI::App& app, const std::string& assets);
void addPlotCommand(CLI::App& app);

}  // namespace sparring::lab
