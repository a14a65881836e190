// Plan commitment in the boxer's controller: off changes nothing, a commitment holds the
// sent plan while the command stays, a command change releases it at once; and the drag
// commander, the benches' stand-in for a person's mouse.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "controllers/boxer_controller.h"
#include "engine/asset_error.h"
#include "game/ai_commander.h"
#include "game/content.h"
#include "game/drag_commander.h"
#include "game/offline_match.h"
#include "test_files.h"
#include "test_scenes.h"

using namespace sparring;

namespace {

// Recorded with the controller as it was before commitment existed (main 2544356): with
// commitment off, the same match must end in the same state, bit for bit.
constexpr uint64_t kPinnedMatchHash = 0x001f3f165230954dull;

uint64_t pinnedMatch(CommitmentMode mode) {
  Content content = loadContent();
  ControllerOptions red = withEvaluationBudget(content.controller, 16, 1);
  red.commitment.mode = mode;
  ControllerOptions blue = withEvaluationBudget(red, 16, 2);
  OfflineMatch m(content.scene, content.rules, red, blue, 1);
  AiCommander ai[2] = {AiCommander(0, 1, 0.8), AiCommander(1, 2, 0.8)};
  for (int t = 0; t < 90; ++t) {
    for (int b = 0; b < 2; ++b) m.setCommand(b, ai[b].decide(m.world(), m.tickSeconds()));
    m.tick();
  }
  return m.world().stateHash();
}

ControllerOptions committedSettings(CommitmentMode mode) {
  ControllerOptions s = loadContent().controller;
  s.evaluationsPerTick = 30;
  s.commitment.mode = mode;
  s.commitment.ticks = 9;
  s.commitment.weight = 1e6;   // Deviation: nothing is worth a change
  s.commitment.margin = 1.0;   // Margin: no candidate can save all of the cost
  return s;
}

// The largest difference between the targets a plan had for the coming tick and the action taken.
double offPlan(const TargetPlan& before, std::span<const double> action, const BoxerController& c) {
  std::vector<double> planned(action.size());
  evaluatePlan(before, 2, c.lowerLimits(), c.upperLimits(), planned);
  double worst = 0;
  for (size_t d = 0; d < action.size(); ++d) worst = std::max(worst, std::abs(planned[d] - action[d]));
  return worst;
}

}  // namespace

TEST_CASE("with commitment off a pinned match ends in the state it did before commitment existed", "[controller][commitment]") {
  const uint64_t hash = pinnedMatch(CommitmentMode::Off);
  std::printf("pinned match hash with commitment off: 0x%016llx\n", static_cast<unsigned long long>(hash));
  CHECK(hash == kPinnedMatchHash);
  CHECK(pinnedMatch(CommitmentMode::Deviation) != hash);  // and commitment on does change the match
}

TEST_CASE("a committed plan is what the boxer does until a command change releases it", "[controller][commitment]") {
  const SceneDef scene = test::ringScene();
  for (CommitmentMode mode : {CommitmentMode::Deviation, CommitmentMode::Margin, CommitmentMode::Freeze}) {
    INFO(commitmentModeName(mode));
    World match(scene);
    BoxerController ctl(scene, 0, committedSettings(mode), 1);
    auto step = [&](std::span<const double> action) {
      match.setTargets(0, std::vector<double>(action.begin(), action.end()));
      match.step();
      match.step();
    };
    Eigen::Vector3d target(0.4, 0.2, 1.4);
    ctl.setCommand(BoxerCommand::moveHand(0, target));
    step(ctl.tick(match.capture(), {}));
    CHECK_FALSE(ctl.stats().committed);  // the first plan is free
    for (int t = 0; t < 8; ++t) {
      // A drag: the target moves 3 cm a tick, which the plan absorbs.
      target.y() -= 0.03;
      ctl.setCommand(BoxerCommand::moveHand(0, target));
      const TargetPlan before = ctl.plan();
      auto action = ctl.tick(match.capture(), {});
      CHECK(ctl.stats().committed);
      if (mode == CommitmentMode::Deviation) CHECK(offPlan(before, action, ctl) < 1e-3);
      else CHECK(offPlan(before, action, ctl) == 0.0);
      step(action);
    }
    // The other hand, somewhere else: released within the tick, and the action leaves the plan.
    ctl.setCommand(BoxerCommand::moveHand(1, {0.35, -0.25, 1.25}));
    const TargetPlan before = ctl.plan();
    auto action = ctl.tick(match.capture(), {});
    CHECK_FALSE(ctl.stats().committed);
    CHECK(offPlan(before, action, ctl) > 0.01);
    step(action);
    // A target that jumps further than release_m releases too.
    ctl.setCommand(BoxerCommand::moveHand(1, {0.35, 0.05, 1.45}));
    ctl.tick(match.capture(), {});
    CHECK_FALSE(ctl.stats().committed);
  }
}

TEST_CASE("a release is another type, hand or bone, or a target moved further than release_m", "[controller][commitment]") {
  const BoxerCommand move = BoxerCommand::moveHand(0, {0.4, 0.1, 1.3});
  CHECK_FALSE(commandReleasesCommitment(move, BoxerCommand::moveHand(0, {0.43, 0.1, 1.3}), 0.1));
  CHECK(commandReleasesCommitment(move, BoxerCommand::moveHand(0, {0.55, 0.1, 1.3}), 0.1));
  CHECK(commandReleasesCommitment(move, BoxerCommand::moveHand(1, {0.4, 0.1, 1.3}), 0.1));
  CHECK(commandReleasesCommitment(move, BoxerCommand::punch(0, 3), 0.1));
  CHECK(commandReleasesCommitment(BoxerCommand::punch(0, 3), BoxerCommand::punch(0, 4), 0.1));
  CHECK_FALSE(commandReleasesCommitment(BoxerCommand::guard(), BoxerCommand::guard(), 0.1));
  CHECK(commandReleasesCommitment(BoxerCommand::guard(), BoxerCommand::ready(), 0.1));
}

TEST_CASE("the commitment settings are read from the controller file and bad ones name the field", "[controller][commitment][settings]") {
  const CharacterDef boxer = test::ringScene().characters[0].def;  // a copy: the scene is a temporary
  const test::TempDir dir;
  const std::string path = dir.file("controller.json");
  auto load = [&](const std::string& commitment) {
    std::ofstream(path) << R"({"format": "sparring-controller", "version": 1, "commitment": )" + commitment + "}";
    return loadControllerSettings(path, boxer).commitment;
  };
  const CommitmentOptions c = load(R"({"mode": "margin", "ticks": 12, "margin": 0.2, "weight": 3, "release_m": 0.2})");
  CHECK(c.mode == CommitmentMode::Margin);
  CHECK(c.ticks == 12);
  CHECK(c.margin == 0.2);
  CHECK(c.weight == 3);
  CHECK(c.releaseMeters == 0.2);
  CHECK_THROWS_WITH(load(R"({"mode": "sometimes"})"), Catch::Contains("commitment.mode") && Catch::Contains("unknown commitment mode"));
  CHECK_THROWS_WITH(load(R"({"ticks": 0})"), Catch::Contains("commitment.ticks"));
  CHECK_THROWS_WITH(load(R"({"margin": 1.5})"), Catch::Contains("commitment.margin"));
  CHECK_THROWS_WITH(load(R"({"window": 3})"), Catch::Contains("window"));
}

TEST_CASE("the drag commander drags smoothly, jabs and pauses, and is the same for a seed", "[ai][commitment]") {
  const SceneDef scene = test::ringScene();
  auto run = [&](uint64_t seed) {
    World w(scene);
    DragCommander drag(0, seed);
    std::vector<BoxerCommand> commands;
    for (int t = 0; t < 900; ++t) {  // 30 s
      commands.push_back(drag.decide(w, 1.0 / 30));
      w.step();
      w.step();
    }
    return commands;
  };
  const std::vector<BoxerCommand> a = run(5), b = run(5), c = run(6);
  bool same = true, differs = false;
  for (size_t t = 0; t < a.size(); ++t) {
    same = same && a[t].type == b[t].type && a[t].hand == b[t].hand && a[t].point == b[t].point;
    differs = differs || a[t].type != c[t].type || a[t].point != c[t].point;
  }
  CHECK(same);
  CHECK(differs);
  int jabs = 0, drags = 0, dragTicks = 0;
  double fastest = 0;
  for (size_t t = 1; t < a.size(); ++t) {
    const bool dragging = a[t].type == CommandType::MoveHand, wasDragging = a[t - 1].type == CommandType::MoveHand;
    drags += dragging && !wasDragging;
    jabs += a[t].type == CommandType::Punch && a[t - 1].type != CommandType::Punch;
    if (dragging && wasDragging && a[t].hand == a[t - 1].hand) {
      ++dragTicks;
      fastest = std::max(fastest, (a[t].point - a[t - 1].point).norm() * 30);
      // Within a drag the command moves every tick but never releases a commitment.
      CHECK_FALSE(commandReleasesCommitment(a[t - 1], a[t], CommitmentOptions{}.releaseMeters));
    }
  }
  INFO("drags " << drags << ", jabs " << jabs << ", drag ticks " << dragTicks << ", fastest " << fastest << " m/s");
  CHECK(drags >= 5);
  CHECK(jabs >= 2);
  CHECK(dragTicks > 300);
  CHECK(fastest <= DragCommander::kMaxSpeed + 1e-9);
  CHECK(fastest > 0.5);
}
