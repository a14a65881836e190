#include "controllers/locomotion/gait_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

namespace sparring {

std::string knownGaitCharacters(const std::filesystem::path& assets) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(assets / "scenes", ec)) {
    if (e.path().extension() != ".json") continue;
    try {
      const SceneDef s = loadScene(e.path().string());
      if (s.characters.size() == 1 && s.characters[0].def.locomotion.present) found.push_back(s.characters[0].def.name);
    } catch (const std::exception&) {
      // A broken scene is not a gait scene; its own loader names the problem when used.
    }
  }
  std::sort(found.begin(), found.end());
  std::string names;
  for (const auto& n : found) names += (names.empty() ? "" : ", ") + n;
  return names.empty() ? "none" : names;
}

// A gait scene is scenes/NAME.json holding that one character on flat ground.
SceneDef loadGaitScene(const std::filesystem::path& assets, const std::string& name) {
  const std::filesystem::path file = assets / "scenes" / (name + ".json");
  if (!std::filesystem::exists(file))
    throw std::invalid_argument("unknown character '" + name + "': no gait scene " + file.string() +
                                " (characters with one: " + knownGaitCharacters(assets) + ")");
  SceneDef scene = loadScene(file.string());
  if (scene.characters.size() != 1 || scene.characters[0].def.name != name)
    throw std::invalid_argument(file.string() + " is not a gait scene of '" + name + "' (it must hold exactly that one character)");
  return scene;
}

GaitRunResult runGait(const SceneDef& scene, const GaitRunOptions& o, const std::function<void(const GaitProgress&)>& progress) {
  if (scene.characters.size() != 1) throw std::invalid_argument("gait: the scene must hold exactly one character");
  const auto start = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  World world(scene);
  const int c = 0;
  GaitTask task(world, c, o.goal);
  const WorldState initial = world.capture();
  FdiMcts planner(world, task, o.planner, o.threads);
  CycleRecorder recorder(world, c, o.maxCycleFrames);
  ClosedCycleSearch search(world, c, o.search);
  const bool closure = o.detector == GaitRunOptions::Detector::Closure;
  GaitRunResult r;
  const long steps = std::lround(o.seconds / world.timestep());
  const long settleStep = std::lround(o.settleSeconds / world.timestep());
  for (long s = 0; s < steps; ++s) {
    planner.step(world);
    if (task.fallen(world)) {
      ++r.falls;
      // A fall resets the character to the start (time keeps running, as released).
      WorldState reset = initial;
      reset.stepCount = world.stepCount();
      world.restore(reset);
      planner.forgetPlans();
      if (!r.cycle) recorder = CycleRecorder(world, c, o.maxCycleFrames);
      search.restart();
    } else if (!r.cycle && s + 1 >= settleStep && (closure ? search.add(world) : recorder.add(world))) {
      r.cycle = closure ? search.cycle() : recorder.cycle();
      r.cycleClosureRatio = closure ? search.bestRatio() : 0;
      r.cycleFoundAtSimSeconds = world.time();
      r.cycleFoundAtWallSeconds = wall();
    }
    GaitRow row;
    row.time = world.time();
    row.speed = task.forwardSpeed(world);
    row.position = task.forwardPosition(world);
    row.height = world.centerOfMass(c).z();
    row.falls = r.falls;
    row.cost = planner.bestCost();
    r.rows.push_back(row);
    if (progress) progress(GaitProgress{r.rows.back(), wall(), r.cycle.has_value()});
    if (o.stopAtCycle && r.cycle) break;
  }
  if (closure && !r.cycle && search.found() && search.bestRatio() <= 2 * o.search.acceptRatio) {
    r.cycle = search.cycle();  // the best cut of the run, closing less well than asked
    r.cycleClosureRatio = search.bestRatio();
    r.cycleFoundAtSimSeconds = r.rows.empty() ? 0 : r.rows.back().time;
    r.cycleFoundAtWallSeconds = wall();
  }
  r.cycleRestarts = recorder.restarts();
  // The summary's window ends where the run did (at the cycle, with stopAtCycle).
  const double end = o.stopAtCycle && !r.rows.empty() ? r.rows.back().time : o.seconds;
  const double from = end - o.summarySeconds;
  double speed = 0;
  int n = 0, fallsBefore = 0;
  for (const GaitRow& row : r.rows) {
    if (row.time <= from + 1e-9) {
      fallsBefore = row.falls;
      continue;
    }
    speed += row.speed, ++n;
  }
  r.meanSpeedLastWindow = n ? speed / n : 0;
  r.fallsLastWindow = r.falls - fallsBefore;
  r.wallSeconds = wall();
  r.timing = planner.timing();
  r.brokenSteps = planner.broken();
  r.actorTrainingCalls = planner.actor().trainingCalls();
  r.actorValidationLoss = planner.actor().validationLoss();
  r.actorTrainingSeconds = planner.actor().trainingSeconds();
  return r;
}

}  // namespace sparring
