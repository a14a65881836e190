#include "game/client/pointer_commands.h"

#include <cmath>

#include "game/client/picking.h"

namespace sparring::client {

BoxerCommand PointerCommands::update(const PointerFrame& f, const SceneDef& scene, const WorldState& state,
                                     int opponent) {
  BoxerCommand command = f.guard ? BoxerCommand::guard() : BoxerCommand::ready();
  for (int b = 0; b < 2; ++b) {
    if (f.down[b] && !wasDown_[b]) pressX_[b] = f.x, pressY_[b] = f.y, pressFrame_[b] = f.frame;
    if (!f.down[b]) continue;
    const Ray ray = cursorRay(f.x, f.y, f.width, f.height, f.view, f.projection);
    if (auto hit = pickBone(ray, scene, state, opponent)) command = BoxerCommand::punch(b, hit->bone, hit->localOffset);
    else command = BoxerCommand::moveHand(b, planePoint(ray, f.depth));
  }
  if (f.down[0] || f.down[1]) jabUntil_ = -1;  // a press takes over from a jab
  for (int b = 0; b < 2; ++b) {
    if (wasDown_[b] && !f.down[b]) {
      const double dx = f.x - pressX_[b], dy = f.y - pressY_[b];
      if (f.frame - pressFrame_[b] < kFlickFrames && std::hypot(dx, dy) > kFlickShare * f.height && dy < 0)
        jabUntil_ = f.now + kJabSeconds, jabHand_ = b;  // flick up: jab
    }
    wasDown_[b] = f.down[b];
  }
  if (!f.down[0] && !f.down[1] && f.now < jabUntil_)
    command = BoxerCommand::punch(jabHand_, scene.characters[opponent].def.boneIndex("head"));
  return command;
}

}  // namespace sparring::client
