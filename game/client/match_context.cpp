#include "game/client/match_context.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>

namespace sparring::client {

glm::mat4 MatchCamera::view(int self) const {
  const glm::vec3 focus(0.45f, 0, 1.35f);
  const double y = yaw + (self == 1 ? M_PI : 0.0);
  const glm::vec3 eye = focus + glm::vec3(-std::cos(y) * distance, -std::sin(y) * distance, 0.35f * distance);
  return glm::lookAt(eye, focus, glm::vec3(0, 0, 1));
}

glm::mat4 MatchCamera::projection(const FrameView& v) const {
  return glm::perspective(glm::radians(50.0f), float(v.width) / std::max(1, v.height), 0.05f, 50.0f);
}

void MatchCamera::steer(const FrameInput& in) {
  if (in.held.orbitLeft) yaw += 0.02;
  if (in.held.orbitRight) yaw -= 0.02;
  if (in.held.zoomIn) distance = std::max(1.2, distance - 0.02);
  if (in.held.zoomOut) distance = std::min(5.0, distance + 0.02);
  depth = std::clamp(depth + 0.02 * in.wheel, 0.2, 0.8);
}

MatchContext::MatchContext(const Content& c, const ClientOptions& o)
    : content(c),
      options(o),
      renderer(c.scene, Renderer::Stage::Ring, !o.noShadows),
      practice(c, o.difficulty, o.net.player.threads),
      hits(c.rules.health),
      sound(o.mute),
      difficulty(o.difficulty) {
  std::snprintf(password, sizeof password, "%s", o.net.player.password.c_str());
  practice.setSpeed(o.speed);
  if (!o.noSave) practice.setAutosave(replayFolder().string(), 5);
  if (o.frameTime <= 0) practice.start();  // scripted runs step it with the frames instead
  if (!sound.problem().empty()) std::fprintf(stderr, "sparring: %s\n", sound.problem().c_str());
}

void MatchContext::handleSharedInput(const FrameInput& in) {
  for (const std::string& key : in.keys) {
    const auto b = bindingFor(KeyScreen::Match, key);
    if (!b) continue;
    if (b->action == KeyAction::Debug) showDebug = !showDebug;
    if (b->action == KeyAction::Sound) {
      sound.setMuted(!sound.muted());
      toast(sound.muted() ? "sound off (M)" : "sound on (M)", 2, in.view.now);
    }
  }
  camera.steer(in);
}

PointerFrame MatchContext::pointerFrame(const FrameInput& in, int self) const {
  PointerFrame f;
  f.frame = in.view.frame;
  f.now = in.view.now;
  f.down[0] = in.down[0], f.down[1] = in.down[1];
  f.x = in.x, f.y = in.y;
  f.width = in.view.width, f.height = in.view.height;
  f.view = camera.view(self), f.projection = camera.projection(in.view);
  f.depth = camera.depth;
  f.guard = in.held.guard;
  return f;
}

void MatchContext::toast(const std::string& text, double seconds, double now) {
  toast_ = text;
  toastUntil_ = now + seconds;
}

void MatchContext::drawMatch(const SessionView& shown, const FrameView& v, const BoxerCommand* command) {
  const long hitsBefore = hits.lastSerial();
  hits.update(shown.hits, shown.score.health, v.now);
  if (hits.lastSerial() > hitsBefore) {
    hitFrames.push_back(v.frame);
    for (const HitMark& h : shown.hits)
      if (h.serial > hitsBefore) sound.punch(std::clamp(4 * h.damage / content.rules.health, 0.0, 1.0));
  }
  const bool newRound = shown.score.round != bellRound_ && shown.score.round > 0 && !shown.over;
  if (shown.haveState && (newRound || (shown.over && !bellOver_))) sound.bell();
  bellRound_ = shown.score.round, bellOver_ = shown.over;

  const Eigen::Vector3d shake = hits.shake(v.now);
  const glm::mat4 view = glm::translate(camera.view(shown.self), glm::vec3(float(shake.x()), float(shake.y()), float(shake.z())));
  renderer.beginFrame(v.width, v.height, view, camera.projection(v));
  renderer.drawScene(shown.previous, shown.current, shown.alpha);
  for (const HitFeedback::Spot& spot : hits.spots(v.now)) {
    const float h = spot.heat;
    renderer.drawMarker(glm::vec3(spot.position.x(), spot.position.y(), spot.position.z()), spot.radius,
                        {1.0f, 0.45f + 0.5f * h, 0.1f + 0.7f * h * h}, /*onTop=*/true);
  }
  // A tenth of a second into the first landed punch's flash.
  const std::string& shot = options.hitScreenshot;
  if (!shot.empty() && !hitFrames.empty() && hitFrames.front() + 3 == v.frame && !writeScreenshot(shot, v.width, v.height))
    std::fprintf(stderr, "sparring: cannot write %s\n", shot.c_str());
  if (command && command->type != CommandType::Ready) {
    std::vector<glm::vec3> points;
    for (const auto& p : shown.path) points.emplace_back(p.x(), p.y(), p.z());
    renderer.drawPath(points, {1.0f, 0.85f, 0.2f});
    if (command->type == CommandType::MoveHand)
      renderer.drawMarker(glm::vec3(command->point.x(), command->point.y(), command->point.z()), 0.025f, {0.3f, 1.0f, 0.4f});
  }
}

void MatchContext::drawToast(const FrameView& v) const {
  if (toast_.empty() || v.now >= toastUntil_) return;
  ImGui::SetNextWindowPos(ImVec2(v.width * 0.5f, v.height - 40.0f), ImGuiCond_Always, ImVec2(0.5f, 1.0f));
  ImGui::Begin("toast", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoInputs);
  ImGui::TextUnformatted(toast_.c_str());
  ImGui::End();
}

}  // namespace sparring::client
