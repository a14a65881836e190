#pragma once
// `sparring-lab gait` (lab_gait.cpp).
#include <CLI/CLI.hpp>
#include <string>

namespace sparring::lab {

void addGaitCommand(CLI::App& app, const std::string& assets);

}  // namespace sparring::lab
