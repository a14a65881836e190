#pragma once
// `sparring-lab gait` (lab_gait.cpp).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <string>

#include "controllers/learning/communicator.h"

namespace sparring::lab {

struct GaitOptions {
  std::string character, out, record;
  double seconds = 180, settle = 60;  // settle: the default becomes seconds / 3 for runs shorter than it
  uint64_t seed = 1;
  int threads = 2, trajectories = 64, horizon = 36, maxCycleFrames = 150;
  bool noActor = false, quiet = false;
  bool stopAtCycle = false;  // end the run when the cycle is cut out
  std::string detector = "released";  // released (the end-effector rule) or closure (the best-closing window)
  bool summaryLine = true;   // the run's result on stdout (an MPI job's rank 0 prints every rank's)
  std::string solver;        // empty: the scene's
  int iterations = 0;        // 0: the scene's
  std::string planningSolver;  // empty: the scene's; quick: QuickStep for the planning rollouts only
  int planningIterations = 0;  // 0: the scene's
};

// One search into o.out: gait.csv, summary.json and, when one is found, cycle.json.
// Throws std::runtime_error when no cycle is found (its files stand).
void runGaitSearch(GaitOptions o, const std::filesystem::path& assets, bool settleGiven);

// Under an MPI job of K ranks, rank r searches with seed + r into OUT/seed-S, and rank 0
// writes OUT/job.json (every search's result) and copies the cycle found first (in
// simulated time) to OUT/cycle.json: independent searches, as seeds differ in luck.
void addGaitCommand(CLI::App& app, const std::string& assets, Communicator& comm);

}  // namespace sparring::lab
