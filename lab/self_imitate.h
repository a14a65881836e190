#pragma once
// `sparring-lab self-imitate` (lab_self_imitate.cpp): gait, imitation, evaluation.
#include <CLI/CLI.hpp>
#include <string>

#include "lab/train.h"

namespace sparring::lab {

// What self-imitate runs for a character: the gait search's budget and the training
// settings that make its cycle a walking policy.
struct SelfImitationRecipe {
  double gaitSeconds = 120, settleSeconds = 30;  // simulated
  int trajectories = 64, horizon = 36;           // FDI-MCTS (the released 64 x 36)
  TrainRunOptions train;
};
SelfImitationRecipe selfImitationRecipe(const std::string& character);

void addSelfImitateCommand(CLI::App& app, const std::string& assets);
// `sparring-lab cycle`: a cycle's speed, closure and open-loop replay (the oracle).
void addCycleCommand(CLI::App& app, const std::string& assets);
// `sparring-lab walk`: an imitate policy's walking test (the self-imitate evaluation).
void addWalkCommand(CLI::App& app, const std::string& assets);

}  // namespace sparring::lab
