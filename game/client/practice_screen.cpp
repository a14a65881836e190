// The practice match against the AI: the pointer commands red, P pauses, R rematches,
// 1-5 set the speed, F5 saves a replay, Esc goes back to the menu.
#include <imgui.h>

#include <cstdio>
#include <ctime>
#include <filesystem>

#include "game/client/screens.h"

namespace sparring::client {

namespace {

class PracticeScreen : public Screen {
 public:
  PracticeScreen(MatchContext& m, Navigator& nav) : m_(m), nav_(nav) { m_.practice.setPaused(false); }

  void update(const FrameInput& in) override {
    m_.handleSharedInput(in);
    PracticeSession& p = m_.practice;
    for (const std::string& key : in.keys) {
      const auto b = bindingFor(KeyScreen::Match, key);
      if (!b) continue;
      switch (b->action) {
        case KeyAction::Pause: p.setPaused(!p.paused()); break;
        case KeyAction::Rematch: p.restart(); break;
        case KeyAction::Speed: p.setSpeed(kSpeeds[b->speed]); break;
        case KeyAction::SaveReplay: saveReplayNow(in.view.now); break;
        case KeyAction::Leave: nav_.showMenu(); break;
        default: break;
      }
    }
    const SessionView shown = p.sessionView();
    const BoxerCommand command = pointer_.update(m_.pointerFrame(in, shown.self), m_.content.scene, shown.current, 1 - shown.self);
    if (command.type == CommandType::MoveHand) m_.tutorial.moved = true;
    if (command.type == CommandType::Guard) m_.tutorial.guarded = true;
    p.setHumanCommand(command);
    if (in.lockstep) p.update(in.seconds);
    if (shown.score.landed[shown.self] > 0) m_.tutorial.punched = true;
  }

  void draw(const FrameView& v) override {
    const BoxerCommand command = m_.practice.humanCommand();
    m_.drawMatch(m_.practice.sessionView(), v, &command);
    drawPracticeHud(m_.practice, m_.difficulty, command, m_.hits);
    if (!m_.tutorial.done() && !m_.tutorial.dismissed) drawTutorial(m_.tutorial, v.width);
    if (m_.showDebug) drawControllerPanel(m_.practice);
    m_.drawToast(v);
  }

  uint32_t ticksPlayed() const override { return static_cast<uint32_t>(m_.practice.ticks()); }

 private:
  void saveReplayNow(double now) {
    const auto t = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&t));
    const std::filesystem::path file = replayFolder() / ("saved-" + std::string(stamp) + ".replay");
    std::string said;
    try {
      std::filesystem::create_directories(file.parent_path());
      saveReplay(m_.practice.replay(), file.string());
      said = "replay saved: " + file.string();
    } catch (const std::exception& e) {
      said = std::string("cannot save the replay: ") + e.what();
    }
    std::fprintf(stderr, "sparring: %s\n", said.c_str());
    m_.toast(said, 4, now);
  }

  MatchContext& m_;
  Navigator& nav_;
  PointerCommands pointer_;
};

}  // namespace

std::unique_ptr<Screen> makePracticeScreen(MatchContext& match, Navigator& nav) {
  return std::make_unique<PracticeScreen>(match, nav);
}

}  // namespace sparring::client
