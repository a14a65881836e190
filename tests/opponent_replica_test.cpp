// The opponent's replica (game/net/opponent_replica.h): what it is given is what the
// opponent's controller had, so with per-tick random streams it repeats that search.
#include <catch2/catch.hpp>

#include "controllers/boxer_settings.h"
#include "game/content.h"
#include "controllers/tick_clock.h"
#include "game/net/opponent_replica.h"

using namespace sparring;

namespace {

// Blue's two control ticks from the opening, and its state and plan between them.
struct BlueTicks {
  WorldState second;          // the state of its second tick
  TargetPlan first;           // the plan of its first
  std::vector<double> targets;  // the second tick's targets
};

BlueTicks blueTicks(const Content& content, const ControllerOptions& settings, const BoxerCommand& command) {
  World world(content.scene);
  BoxerController blue(content.scene, 1, settings);
  blue.setCommand(command);
  BlueTicks t;
  const auto a = blue.tick(world.capture(), {});
  world.setTargets(1, a);
  for (int s = 0; s < physicsStepsPerTick(1.0 / blue.tickSeconds(), world.timestep()); ++s) world.step();
  t.first = blue.plan();
  t.second = world.capture();
  const auto b = blue.tick(t.second, {});
  t.targets.assign(b.begin(), b.end());
  return t;
}

}  // namespace

TEST_CASE("a replica given what the opponent had repeats its choice when both draw per tick", "[controller][opponent]") {
  const Content content = loadContent();
  const BoxerCommand punch = BoxerCommand::punch(1, World(content.scene).character(0).boneIndex("head"));
  ControllerOptions settings = withEvaluationBudget(content.controller, 16, 5);
  settings.seedPerTick = true;
  const BlueTicks blue = blueTicks(content, settings, punch);

  OpponentReplica replica(content.scene, 1, settings, 16, /*useMean=*/false);
  const auto same = replica.act(blue.second, blue.first, punch, {});
  CHECK(std::vector<double>(same.begin(), same.end()) == blue.targets);

  // Without per-tick streams its random numbers are its own: another search, other targets.
  settings.seedPerTick = false;
  const BlueTicks unseeded = blueTicks(content, settings, punch);
  OpponentReplica own(content.scene, 1, settings, 16, false);
  const auto other = own.act(unseeded.second, unseeded.first, punch, {});
  CHECK(std::vector<double>(other.begin(), other.end()) != unseeded.targets);
  // And another command is another search.
  const auto guarding = replica.act(blue.second, blue.first, BoxerCommand::guard(), {});
  CHECK(std::vector<double>(guarding.begin(), guarding.end()) != blue.targets);
}
