// A networked match: hosted here (a listen server) or joined, played with the pointer,
// or watched from a spectator seat. The server owns pause, rematch and speed; Esc
// leaves for the menu. Until the first state arrives, the practice match shows behind.
#include "game/client/screens.h"

namespace sparring::client {

namespace {

class NetworkScreen : public Screen {
 public:
  NetworkScreen(MatchContext& m, Navigator& nav, const NetSessionOptions& params)
      : m_(m), nav_(nav), watching_(params.spectate && !params.host) {
    m_.practice.setPaused(true);  // it waits, and leaves the CPU to the planner
    net_ = std::make_unique<NetSession>(m_.content, params);
  }

  void update(const FrameInput& in) override {
    m_.handleSharedInput(in);
    for (const std::string& key : in.keys) {
      const auto b = bindingFor(KeyScreen::Match, key);
      if (b && b->action == KeyAction::Leave) nav_.showMenu();
    }
    if (watching_) return;
    const SessionView shown = net_->sessionView();
    net_->setHumanCommand(pointer_.update(m_.pointerFrame(in, shown.self), m_.content.scene, shown.current, 1 - shown.self));
  }

  void draw(const FrameView& v) override {
    const NetSession::View view = net_->view();
    const BoxerCommand command = net_->humanCommand();
    if (view.shown.haveState) m_.drawMatch(view.shown, v, watching_ ? nullptr : &command);
    else m_.drawMatch(m_.practice.sessionView(), v);
    drawNetHud(view, *net_, m_.content.rules, v.width, m_.hits);
    m_.drawToast(v);
  }

  uint32_t ticksPlayed() const override { return net_->view().tick; }
  const NetSession* network() const override { return net_.get(); }

 private:
  MatchContext& m_;
  Navigator& nav_;
  bool watching_;
  std::unique_ptr<NetSession> net_;
  PointerCommands pointer_;
};

}  // namespace

std::unique_ptr<Screen> makeNetworkScreen(MatchContext& match, Navigator& nav, const NetSessionOptions& params) {
  return std::make_unique<NetworkScreen>(match, nav, params);
}

}  // namespace sparring::client
