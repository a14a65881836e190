// What the client's screens read without a window: the key map each screen acts on,
// scripted input as a frame's input, and the report scripts read at exit.
#include <catch2/catch.hpp>
#include <fstream>

#include "game/client/client_report.h"
#include "game/client/input_script.h"
#include "game/client/key_map.h"
#include "game/content.h"
#include "test_files.h"

using namespace sparring;
using namespace sparring::client;

namespace {

KeyAction actionOf(KeyScreen screen, const char* key) {
  const auto b = bindingFor(screen, key);
  REQUIRE(b);
  return b->action;
}

}  // namespace

TEST_CASE("each screen acts on its own keys, from one table", "[client]") {
  CHECK(actionOf(KeyScreen::Match, "p") == KeyAction::Pause);
  CHECK(actionOf(KeyScreen::Match, "r") == KeyAction::Rematch);
  CHECK(actionOf(KeyScreen::Match, "f5") == KeyAction::SaveReplay);
  CHECK(actionOf(KeyScreen::Match, "esc") == KeyAction::Leave);
  CHECK(actionOf(KeyScreen::Replay, "e") == KeyAction::Reenter);
  CHECK(actionOf(KeyScreen::Replay, "space") == KeyAction::Pause);
  CHECK(actionOf(KeyScreen::Replay, ",") == KeyAction::SeekBack);
  CHECK(actionOf(KeyScreen::Policy, "r") == KeyAction::Restart);   // R: a rematch in a match, a new episode here
  CHECK(actionOf(KeyScreen::Policy, "g") == KeyAction::PushBehind);
  CHECK_FALSE(bindingFor(KeyScreen::Match, "g"));  // the guard is held, not pressed
  CHECK_FALSE(bindingFor(KeyScreen::Match, "e"));
  CHECK_FALSE(bindingFor(KeyScreen::Cycle, "r"));
  for (KeyScreen s : {KeyScreen::Match, KeyScreen::Replay, KeyScreen::Cycle, KeyScreen::Policy}) {
    CHECK(actionOf(s, "esc") == KeyAction::Leave);
    for (int i = 0; i < 5; ++i) {
      const auto b = bindingFor(s, std::to_string(i + 1));
      REQUIRE(b);
      CHECK(b->action == KeyAction::Speed);
      CHECK(b->speed == i);
    }
  }
  // A script may press every bound key and the held ones, and nothing else.
  for (const char* key : {"p", "f1", "f5", "m", "esc", "space", ",", ".", "home", "e", "f", "g", "left", "+", "3"})
    CHECK(isKeyName(key));
  CHECK_FALSE(isKeyName("q"));
  CHECK_FALSE(isKeyName("P"));
  CHECK(keyHelp(KeyScreen::Replay).find("P/Space pause") != std::string::npos);
  CHECK(keyHelp(KeyScreen::Replay).find("E re-enter") != std::string::npos);
  CHECK(keyHelp(KeyScreen::Match).find("Esc menu") != std::string::npos);
}

TEST_CASE("an input script that presses an unknown key is refused at its line", "[client]") {
  test::TempDir dir;
  const std::string path = dir.file("keys.script");
  std::ofstream(path) << "0 key p\n# a comment\n2 key q\n";
  CHECK_THROWS_WITH(loadInputScript(path), Catch::Contains(path + ":3:") && Catch::Contains("unknown key 'q'"));
}

TEST_CASE("a scripted input plays its events into the frames and waits for the match", "[client]") {
  test::TempDir dir;
  const std::string path = dir.file("play.script");
  std::ofstream(path) << "0 down left 0.5 0.25\n1 key g\n1 key 2\n2 wait tick 10\n3 up left\n";
  ScriptedInput script(loadInputScript(path));
  const auto frame = [&](uint32_t ticks) {
    FrameInput in;
    in.view.width = 1280, in.view.height = 720;
    script.play(in, ticks);
    script.endFrame();
    return in;
  };
  const FrameInput f0 = frame(0);
  CHECK(f0.down[0]);
  CHECK(f0.x == 640);
  CHECK(f0.y == 180);
  const FrameInput f1 = frame(0);
  CHECK(f1.keys == std::vector<std::string>{"g", "2"});
  CHECK(f1.held.guard);    // `key g` toggles the held guard ...
  CHECK(f1.down[0]);       // ... and the button stays down
  frame(5);                // frame 2 waits for tick 10
  CHECK(script.waiting());
  CHECK(script.frame() == 2);
  frame(9);
  CHECK(script.frame() == 2);
  const FrameInput f2 = frame(10);  // the match got there: frame 2 runs
  CHECK_FALSE(script.waiting());
  CHECK(f2.held.guard);
  CHECK(script.frame() == 3);
  const FrameInput f3 = frame(10);
  CHECK_FALSE(f3.down[0]);
  CHECK(f3.keys.empty());
}

TEST_CASE("the client's report holds the practice match, and the networked one when open", "[client]") {
  Content content = loadContent();
  PracticeSession practice(content, 0.5, 1);
  practice.setHumanCommand(BoxerCommand::guard());
  for (int i = 0; i < 3; ++i) practice.update(1.0 / 30);
  ClientRun run;
  run.frames = 42, run.hitFrames = {7, 19}, run.sound = "none";
  const nlohmann::json r = clientReport(run, practice, practice, nullptr);
  CHECK(r["frames"] == 42);
  CHECK(r["ticks"] == practice.ticks());
  CHECK(r["commands_received"] == nlohmann::json::array({"guard"}));
  CHECK(r["red_health"] == content.rules.health);
  CHECK(r["red_punches_landed"] == 0);
  CHECK(r["hit_frames"] == nlohmann::json::array({7, 19}));
  CHECK(r["lan_servers"].empty());
  CHECK_FALSE(r.contains("net_status"));

  NetSession::View net;
  net.status = NetPlayer::Status::Playing;
  net.slot = 1;
  net.tick = 300;
  net.shown.score.health[0] = 40, net.shown.score.health[1] = 65;
  net.shown.score.landed[1] = 3;
  net.shown.over = true;
  const nlohmann::json n = clientReport(run, practice, practice, &net);
  CHECK(n["net_status"] == "playing");
  CHECK(n["net_slot"] == 1);
  CHECK(n["net_tick"] == 300);
  CHECK(n["net_health"] == nlohmann::json::array({40.0, 65.0}));
  CHECK(n["net_punches_landed"] == nlohmann::json::array({0, 3}));
  CHECK(n["net_match_over"] == true);
}
