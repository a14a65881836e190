#pragma once
// `sparring-lab grid` and `rollout` (lab_tools.cpp), `plot` (lab_plot.cpp).
#include <CLI/CLI.hpp>
#include <string>

namespace sparring::lab {

void addGridCommand(CLI::App& app, const std::string& assets);
void addRolloutCommand(CLI::App& app, const std::string& assets);
void addPlotCommand(CLI::App& app);

}  // namespace sparring::lab
