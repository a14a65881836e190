#pragma once
// `sparring-lab gait` (lab_gait.cpp).
#include <CLI/CLI.hpp>
#include <string>

#include "controllers/learning/communicator.h"

namespace sparring::lab {

// Under an MPI job of K ranks, rank r searches with seed + r into OUT/seed-S, and rank 0
// writes OUT/job.json (every search's result) and copies the cycle found first (in
// simulated time) to OUT/cycle.json: independent searches, as seeds differ in luck.
void addGaitCommand(CLI::App& app, const std::string& assets, Communicator& comm);

}  // namespace sparring::lab
