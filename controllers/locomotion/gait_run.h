#pragma once
// One gait-optimization run (what `sparring-lab gait` does, minus files and printing):
// FDI-MCTS controls one character of a scene for a number of simulated seconds; a fall
// resets the character to the scene's start; after the settle time one cycle is cut
// out of the gait. Each control step yields a row.
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "controllers/locomotion/cycle.h"
#include "controllers/locomotion/cycle_search.h"
#include "controllers/locomotion/fdi_mcts.h"
#include "engine/scene_def.h"

namespace sparring {

struct GaitRunOptions {
  double seconds = 180;        // simulated
  double settleSeconds = 60;   // cycle recording starts here (the released code: 120 s)
  double summarySeconds = 60;  // the summary's window: the last this many seconds
  int maxCycleFrames = 150;    // a recording this long without a repeat starts over
  bool stopAtCycle = false;    // end the run at the control step that completes the cycle
  // How the cycle is cut: Released, the first frame that matches the first by the
  // released end-effector rule; Closure, the window that closes best (cycle_search.h),
  // taken when it closes within the settings' ratio, or at the run's end within twice it.
  enum class Detector { Released, Closure } detector = Detector::Released;
  CycleSearchOptions search;
  int threads = 2;
  FdiMctsOptions planner;
  GaitGoal goal;
};

struct GaitRow {
  double time = 0;      // s, simulated, after the step
  double speed = 0;     // m/s, forward COM speed
  double position = 0;  // m, forward COM position
  double height = 0;    // m, COM height
  int falls = 0;        // cumulative
  double cost = 0;      // the executed plan's cost (sum over its horizon)
};

struct GaitProgress {
  const GaitRow& row;
  double wallSeconds;
  bool cycleFound;
};

struct GaitRunResult {
  std::vector<GaitRow> rows;
  std::optional<Cycle> cycle;
  double cycleFoundAtSimSeconds = 0, cycleFoundAtWallSeconds = 0;
  int cycleRestarts = 0;
  double cycleClosureRatio = 0;  // the cut's closing jump in median steps (Closure detector)
  int falls = 0;
  double meanSpeedLastWindow = 0;  // forward COM speed, mean over the summary window
  int fallsLastWindow = 0;
  double wallSeconds = 0;
  FdiMctsTiming timing;
  int brokenSteps = 0;
  int actorTrainingCalls = 0;
  double actorValidationLoss = 0;
  double actorTrainingSeconds = 0;  // wall time of the training threads (beside the control loop)
};

// The gait scene of a character: ASSETS/scenes/NAME.json, holding exactly that one
// character on flat ground. Throws std::invalid_argument naming the file (and the
// characters that have one) when there is none.
SceneDef loadGaitScene(const std::filesystem::path& assets, const std::string& name);
std::string knownGaitCharacters(const std::filesystem::path& assets);  // "mech, orc, wolf"

// progress is called once per control step (cheap callers print every few steps).
GaitRunResult runGait(const SceneDef& scene, const GaitRunOptions& options,
                      const std::function<void(const GaitProgress&)>& progress = {});

}  // namespace sparring
