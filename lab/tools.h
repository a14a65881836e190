#pragma once
// `sparring-lab grid` and `rollout` (lab_tools.cpp), `plot` (lab_plot.cpp), `landscape`
// (lab_landscape.cpp).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <string>
#include <vector>

#include "controllers/learning/communicator.h"

namespace sparring::lab {

// Under an MPI job (comm of K ranks) rank r trains runs r, r + K, ...; rank 0 writes
// the tables once every rank is done.
void addGridCommand(CLI::App& app, const std::string& assets, Communicator& comm);
void addRolloutCommand(CLI::App& app, const std::string& assets);
void addPlotCommand(CLI::App& app);
void addLandscapeCommand(CLI::App& app, const std::string& assets);  // lab_landscape.cpp
void addExploreCommand(CLI::App& app, const std::string& assets, Communicator& comm);  // lab_explore.cpp
void addLlcCommand(CLI::App& app, const std::string& assets);                          // lab_llc.cpp
void addHlcCommand(CLI::App& app, const std::string& assets);                          // lab_hlc.cpp

// "64,64": hidden layer widths (--hidden of train and llc); std::invalid_argument otherwise.
std::vector<int> parseWidths(const std::string& text);  // train.cpp

// Whole env steps in `seconds`, at least 1: int(T / dt) as the LLC paper, so an episode
// never runs past T. rollout --seconds and hlc's episode and horizon share it, so a PPO
// policy's rollout and an hlc result of the same length compare step for step.
inline int stepsIn(double seconds, double stepSeconds) {
  return std::max(1, static_cast<int>(seconds / stepSeconds + 1e-9));
}

// gnuplot, shared by plot and landscape (lab_plot.cpp): a clear error when it is
// missing, a script run from a temporary file, a quoted name it cannot misread.
void requireGnuplot(const std::string& command);
void runGnuplot(const std::string& script);
std::string gnuplotQuoted(std::string s);

}  // namespace sparring::lab
