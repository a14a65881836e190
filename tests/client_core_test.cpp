// The client without a window: the pointer-to-command mapping, picking and the
// cursor ray, input scripts and the practice session behind the session seam.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <random>

#include "controllers/envs/env_registry.h"
#include "controllers/learning/policy_file.h"
#include "game/net/correction_smoother.h"
#include "game/client/cycle_playback.h"
#include "game/client/lan_browser.h"
#include "game/client/sound_synth.h"
#include "game/client/policy_playback.h"
#include "game/client/practice_session.h"
#include "game/client/input_script.h"
#include "game/client/picking.h"
#include "game/client/pointer_commands.h"
#include "game/content.h"
#include "test_files.h"

using namespace sparring;
using namespace sparring::client;

namespace {

// The client's camera looking at the ring from behind red (as MatchCamera sets it).
PointerFrame cameraFrame() {
  PointerFrame f;
  f.width = 1280;
  f.height = 720;
  const glm::vec3 focus(0.45f, 0, 1.35f), eye = focus + glm::vec3(-2.3f * 0.9f, -2.3f * 0.43f, 0.35f * 2.3f);
  f.view = glm::lookAt(eye, focus, glm::vec3(0, 0, 1));
  f.projection = glm::perspective(glm::radians(50.0f), 1280.0f / 720.0f, 0.05f, 50.0f);
  return f;
}

// The pixel where a world point appears.
std::pair<double, double> pixelOf(const PointerFrame& f, const Eigen::Vector3d& p) {
  const glm::vec4 clip = f.projection * f.view * glm::vec4(float(p.x()), float(p.y()), float(p.z()), 1.0f);
  return {(clip.x / clip.w * 0.5 + 0.5) * f.width, (1 - (clip.y / clip.w * 0.5 + 0.5)) * f.height};
}

struct Ring {
  Content content = loadContent();
  World world{content.scene};
  WorldState state = world.capture();
  int blueHead = content.scene.characters[1].def.boneIndex("head");
  Eigen::Vector3d headCentre() const { return world.bonePosition(1, blueHead); }
};

}  // namespace

TEST_CASE("the cursor ray passes through the point drawn under the cursor", "[client]") {
  const PointerFrame f = cameraFrame();
  const Eigen::Vector3d p(0.5, 0.1, 1.4);
  const auto [x, y] = pixelOf(f, p);
  const Ray r = cursorRay(x, y, f.width, f.height, f.view, f.projection);
  CHECK(r.direction.norm() == Approx(1));
  const Eigen::Vector3d toP = p - r.origin;
  CHECK((toP - toP.dot(r.direction) * r.direction).norm() < 2e-3);  // the point is on the ray
  CHECK(planePoint(r, 0.5).x() == Approx(0.5));
  CHECK((planePoint(r, 0.5) - p).norm() < 2e-3);
}

TEST_CASE("picking finds the opponent's head under the cursor and misses beside it", "[client]") {
  Ring ring;
  const PointerFrame f = cameraFrame();
  const auto [x, y] = pixelOf(f, ring.headCentre());
  const auto hit = pickBone(cursorRay(x, y, f.width, f.height, f.view, f.projection), ring.content.scene, ring.state, 1);
  REQUIRE(hit);
  CHECK(hit->bone == ring.blueHead);
  CHECK(hit->localOffset.norm() < 0.15);  // on the head, not far off it
  const auto above = pickBone(cursorRay(x, y - 200, f.width, f.height, f.view, f.projection), ring.content.scene, ring.state, 1);
  CHECK_FALSE(above);
}

TEST_CASE("a drag moves a hand, onto the opponent it punches, a flick jabs, G guards", "[client]") {
  Ring ring;
  PointerCommands commands;
  PointerFrame f = cameraFrame();
  auto at = [&](long frame, bool left, bool right, double x, double y) {
    f.frame = frame;
    f.now = frame / 60.0;
    f.down[0] = left, f.down[1] = right;
    f.x = x, f.y = y;
    return commands.update(f, ring.content.scene, ring.state, 1);
  };
  // Nothing held: ready, or guard with G.
  CHECK(at(0, false, false, 100, 100).type == CommandType::Ready);
  f.guard = true;
  CHECK(at(1, false, false, 100, 100).type == CommandType::Guard);
  f.guard = false;
  // The left button held over empty space: the left hand to the plane point.
  const Eigen::Vector3d target(0.45, 0.15, 1.3);
  const auto [tx, ty] = pixelOf(f, target);
  BoxerCommand c = at(2, true, false, tx, ty);
  CHECK(c.type == CommandType::MoveHand);
  CHECK(c.hand == 0);
  CHECK((c.point - target).norm() < 5e-3);
  // The right button over blue's head: a right-hand punch at the head.
  at(3, false, false, tx, ty);
  const auto [hx, hy] = pixelOf(f, ring.headCentre());
  c = at(40, false, true, hx, hy);
  CHECK(c.type == CommandType::Punch);
  CHECK(c.hand == 1);
  CHECK(c.targetBone == ring.blueHead);
  // A slow release is no jab; a quick upward flick is.
  CHECK(at(80, false, false, hx, hy).type == CommandType::Ready);
  at(100, true, false, 640, 500);
  c = at(105, false, false, 640, 400);
  CHECK(c.type == CommandType::Punch);
  CHECK(c.hand == 0);
  CHECK(c.targetBone == ring.blueHead);
  // The jab holds for kJabSeconds (the controller reads its command once a tick), then ends.
  CHECK(at(105 + long(kJabSeconds * 60) - 2, false, false, 640, 400).type == CommandType::Punch);
  CHECK(at(105 + long(kJabSeconds * 60) + 2, false, false, 640, 400).type == CommandType::Ready);
  // A quick flick down (or too short a one) is not.
  at(160, true, false, 640, 400);
  CHECK(at(165, false, false, 640, 500).type == CommandType::Ready);
  at(170, true, false, 640, 400);
  CHECK(at(171, false, false, 640, 390).type == CommandType::Ready);
}

TEST_CASE("input scripts parse, and a malformed line names the file and line", "[client]") {
  test::TempDir dir;
  const std::string good = dir.file("good.script");
  std::ofstream(good) << "# a comment\n\n10 down left 0.5 0.25\n12 move 0.6 0.3\n20 up left\n21 key g\n22 wheel -1\n";
  const auto events = loadInputScript(good);
  REQUIRE(events.size() == 5);
  CHECK(events[0].frame == 10);
  CHECK(events[0].type == "down");
  CHECK(events[0].arg == "left");
  CHECK(events[0].x == 0.5);
  CHECK(events[0].y == 0.25);
  CHECK(events[3].arg == "g");
  CHECK(events[4].x == -1);
  for (const auto& [text, line] : std::vector<std::pair<std::string, int>>{
           {"10 down left 0.5 0.25\n11 jump\n", 2}, {"x down left 0.5 0.5\n", 1}, {"1 down middle 0.5 0.5\n", 1},
           {"\n\n3 move 0.5\n", 3}}) {
    const std::string bad = dir.file("bad.script");
    std::ofstream(bad) << text;
    INFO(text);
    CHECK_THROWS_WITH(loadInputScript(bad), Catch::StartsWith(bad + ":" + std::to_string(line) + ":"));
  }
  CHECK_THROWS_WITH(loadInputScript(dir.file("missing.script")), Catch::Contains("missing.script"));
}

TEST_CASE("the practice session plays the human's command and scores by the rules", "[client]") {
  Content content = loadContent();
  PracticeSession session(content, 0.5, 1);
  session.setSpeed(1.0);
  const SessionView opening = session.sessionView();
  CHECK(opening.self == 0);
  CHECK(opening.score.health[0] == content.rules.health);
  CHECK(opening.score.round == 1);
  session.setHumanCommand(BoxerCommand::guard());
  session.setHumanCommand(BoxerCommand::guard());  // the same command again is no change
  session.setHumanCommand(BoxerCommand::ready());
  REQUIRE(session.commandsReceived().size() == 2);
  CHECK(session.commandsReceived()[0].type == CommandType::Guard);
  int ran = 0;
  for (int frame = 0; frame < 10; ++frame) ran += session.update(1.0 / 30);
  CHECK(ran == 10);
  const SessionView after = session.sessionView();
  CHECK(after.score.roundTimeLeft == Approx(content.rules.roundSeconds - 10.0 / content.rules.tickHz));
  CHECK(after.current.stepCount > opening.current.stepCount);
  // Punch the AI's head until punches land: health and counts follow the hits, each
  // taking the damage the rules give it.
  const int head = World(content.scene).character(1).boneIndex("head");
  session.setHumanCommand(BoxerCommand::punch(1, head));
  SessionView v = session.sessionView();
  for (int frame = 0; frame < 240 && v.score.landed[0] < 1; ++frame) {
    session.update(1.0 / 30);
    v = session.sessionView();
  }
  REQUIRE(v.score.landed[0] >= 1);
  double takenByBlue = 0;
  int marksOnBlue = 0;
  for (const HitMark& h : v.hits)
    if (h.defender == 1) takenByBlue += h.damage, ++marksOnBlue;
  CHECK(marksOnBlue == v.score.landed[0]);
  CHECK(takenByBlue > 0);
  CHECK(v.score.health[1] == Approx(content.rules.health - takenByBlue));
  CHECK(v.score.health[0] == content.rules.health - [&] {
    double t = 0;
    for (const HitMark& h : v.hits) if (h.defender == 0) t += h.damage;
    return t;
  }());
}

TEST_CASE("the gait viewer's playback loops the cycle, walking on by its stride", "[client]") {
  const Cycle cycle = loadCycle(test::testDataPath("mech-cycle.json"));
  const int n = static_cast<int>(cycle.frames.size());
  CyclePlayback p(cycle);
  CHECK(p.frame() == 1);
  CHECK(p.previous().bodies[0].position[0] == cycle.frames[0].state.bodies[0].position[0]);
  CHECK(p.stride().norm() > 0.2);  // the mech's cycle moves it forward (0.7 m in this one)
  const double dt = 1.0 / cycle.rateHz;
  for (int i = 0; i < n; ++i) p.advance(dt);
  // One whole cycle on: the same pose, shifted by one stride.
  CHECK(p.pass() == 1);
  CHECK(p.frame() == 1);
  CHECK(p.current().bodies[3].position[0] == Approx(cycle.frames[1].state.bodies[3].position[0] + p.stride().x()));
  CHECK(p.current().bodies[3].quaternion[0] == cycle.frames[1].state.bodies[3].quaternion[0]);
  p.setPaused(true);
  const double before = p.current().bodies[0].position[0];
  p.advance(1.0);
  CHECK(p.current().bodies[0].position[0] == before);
  p.setPaused(false);
  p.setSpeed(0.5);
  p.advance(dt);  // half a frame
  CHECK(p.alpha() == Approx(0.5).margin(1e-9));
}

namespace {

// An untrained imitation policy for the mech (its mean is what the viewer plays).
std::string mechPolicy(const test::TempDir& dir) {
  EnvOptions options;
  options.character = "mech";
  options.reference = test::testDataPath("mech-cycle.json");
  auto env = makeEnv("imitate", assetDir(), options);
  std::mt19937_64 rng(4);
  PolicyOptions pc;
  pc.hidden = {8};
  GaussianPolicy policy(env->spec().observations, env->spec().low, env->spec().high, pc, rng);
  const std::string path = dir.file("policy.json");
  savePolicy(path, "imitate", policy, nullptr, options);
  return path;
}

}  // namespace

TEST_CASE("the policy viewer's playback steps the env in time and is pushed when asked", "[client]") {
  test::TempDir dir;
  const std::string path = mechPolicy(dir);
  CHECK(isPolicyFile(path));
  CHECK_FALSE(isPolicyFile(test::testDataPath("mech-cycle.json")));
  CHECK_FALSE(isPolicyFile(dir.file("missing.json")));

  PolicyPlayback quiet(path, assetDir()), pushed(path, assetDir());
  CHECK(quiet.envName() == "imitate");
  CHECK(quiet.scene().characters.size() == 1);
  // Ten display frames of 1/30 s at 1x: a third of a second of the env, whole steps.
  for (int i = 0; i < 10; ++i) quiet.advance(1.0 / 30);
  CHECK(quiet.episodeSeconds() == Approx(1.0 / 3).margin(1.0 / 30));
  CHECK(quiet.speedTrace().size() == static_cast<size_t>(std::lround(quiet.episodeSeconds() / (1.0 / 30))));
  // Paused, nothing moves.
  const double t = quiet.episodeSeconds();
  quiet.setPaused(true);
  quiet.advance(1.0);
  CHECK(quiet.episodeSeconds() == t);

  // The same episode with a sideways shove at its start drifts sideways.
  for (int i = 0; i < 3; ++i) pushed.advance(1.0 / 30);
  PolicyPlayback again(path, assetDir());
  for (int i = 0; i < 3; ++i) again.advance(1.0 / 30);
  pushed.push(Eigen::Vector3d(0, 0.6, 0));
  for (int i = 0; i < 5; ++i) pushed.advance(1.0 / 30), again.advance(1.0 / 30);
  CHECK(pushed.pushes() == 1);
  CHECK(pushed.rootPosition().y() - again.rootPosition().y() > 0.01);
  // A restart begins a new episode from its start.
  pushed.restart();
  CHECK(pushed.episode() == 1);
  CHECK(pushed.episodeSeconds() == 0);
}

TEST_CASE("the policy viewer refuses a policy without a world or of an unreadable env", "[client]") {
  test::TempDir dir;
  std::mt19937_64 rng(1);
  PolicyOptions pc;
  pc.hidden = {4};
  GaussianPolicy p(3, Eigen::VectorXd::Constant(1, -2), Eigen::VectorXd::Constant(1, 2), pc, rng);
  savePolicy(dir.file("pendulum.json"), "pendulum", p, nullptr);
  CHECK_THROWS_WITH(PolicyPlayback(dir.file("pendulum.json"), assetDir()), Catch::Contains("no physical world"));
  EnvOptions missing;
  missing.character = "mech";
  missing.reference = dir.file("gone.json");
  savePolicy(dir.file("imitate.json"), "imitate", p, nullptr, missing);
  CHECK_THROWS_WITH(PolicyPlayback(dir.file("imitate.json"), assetDir()), Catch::Contains("gone.json"));
}

namespace {
WorldState movingBody(double x, double vx) {
  WorldState s;
  BodyState b{};
  b.position[0] = x;
  b.linearVelocity[0] = vx;
  b.quaternion[0] = 1;
  s.bodies.push_back(b);
  return s;
}
}  // namespace

TEST_CASE("corrections fade in on screen while motion that was predicted passes through", "[client][smoothing]") {
  const double dt = 1.0 / 30;
  CorrectionSmoother smoother(0.1, 0.5);
  // Steady motion the previous frame predicted: drawn exactly where predicted.
  for (int k = 0; k < 10; ++k) {
    const WorldState shown = smoother.smooth(movingBody(k * dt * 2.0, 2.0), dt);
    CHECK(shown.bodies[0].position[0] == Approx(k * dt * 2.0).margin(1e-12));
  }
  CHECK(smoother.offsetMeters() < 1e-12);
  // A 20 cm correction: the first drawn frame keeps most of the old path, then it fades out.
  const double x = 10 * dt * 2.0;
  WorldState shown = smoother.smooth(movingBody(x + 0.2, 2.0), dt);
  CHECK(shown.bodies[0].position[0] < x + 0.2 - 0.1);
  CHECK(smoother.offsetMeters() > 0.1);
  for (int k = 1; k <= 15; ++k) shown = smoother.smooth(movingBody(x + 0.2 + k * dt * 2.0, 2.0), dt);
  CHECK(shown.bodies[0].position[0] == Approx(x + 0.2 + 15 * dt * 2.0).margin(2e-3));  // half a second later: 1 % of it left
  // A jump beyond the snap distance (a reset) is drawn at once.
  shown = smoother.smooth(movingBody(-5, 0), dt);
  CHECK(shown.bodies[0].position[0] == -5);
}

TEST_CASE("the LAN list shows a server answering on loopback and the network once", "[client][lan]") {
  auto found = [](const std::string& address, const std::string& name) {
    net::FoundServer f;
    f.address = address;
    f.status.name = name;
    return f;
  };
  const auto kept = withoutDuplicates({found("192.168.1.5:27960", "ring"), found("127.0.0.1:27960", "ring"),
                                       found("192.168.1.9:27960", "other ring"), found("192.168.1.5:27961", "ring")});
  REQUIRE(kept.size() == 3);
  CHECK(kept[0].address == "127.0.0.1:27960");
  CHECK(kept[1].address == "192.168.1.9:27960");
  CHECK(kept[2].address == "192.168.1.5:27961");
}

TEST_CASE("a landed punch flashes at the contact, shakes the camera and leaves a draining damage trail", "[client][hits]") {
  HitFeedback fx(100, 7);
  const double full[2] = {100, 100}, hurt[2] = {100, 80};
  fx.update({}, full, 0.0);
  CHECK(fx.spots(0.0).empty());
  CHECK(fx.shake(0.0).norm() == 0);
  const HitMark punch{1, Eigen::Vector3d(0.5, 0.1, 1.5), 1, 20};
  fx.update({punch}, hurt, 1.0);
  const auto spots = fx.spots(1.0);
  REQUIRE(spots.size() == 9);  // the flash and its sparks
  CHECK((spots[0].position - punch.position).norm() < 1e-12);
  CHECK(spots[0].heat == Approx(1));
  double shook = 0;
  for (double t = 1.0; t < 1.2; t += 0.005) shook = std::max(shook, fx.shake(t).norm());
  CHECK(shook > 0.01);
  CHECK(fx.shake(1.4).norm() == 0);
  CHECK(fx.spots(1.5).empty());
  // The trail shows the 20 points just lost for half a second, then drains to the health left.
  fx.update({punch}, hurt, 1.3);  // the same punch again: no new effect
  CHECK(fx.spots(1.3).size() == 8);  // no new flash: only the first one's sparks, still flying
  CHECK(fx.trail(1) == 100);
  CHECK(fx.trail(0) == 100);
  for (double t = 1.5; t < 3.0; t += 0.05) fx.update({punch}, hurt, t);
  CHECK(fx.trail(1) == 80);
  // A rematch heals: the trail follows at once.
  fx.update({punch}, full, 3.1);
  CHECK(fx.trail(1) == 100);
}

TEST_CASE("the synthesized thumps grow with the punch and the bell rings twice", "[client][sound]") {
  auto peak = [](const std::vector<int16_t>& s) {
    int p = 0;
    for (int16_t v : s) p = std::max(p, std::abs(int(v)));
    return p;
  };
  const auto soft = punchThump(0.1, 44100), hard = punchThump(1.0, 44100);
  CHECK(hard.size() > soft.size());
  CHECK(peak(hard) > peak(soft));
  // The hardest thump keeps headroom: no sample at full scale (a clipped one cracks).
  CHECK(peak(hard) < 32000);
  CHECK(std::count_if(hard.begin(), hard.end(), [](int16_t v) { return v <= -32767 || v == 32767; }) == 0);
  CHECK(punchThump(0.5, 44100, 3) == punchThump(0.5, 44100, 3));
  CHECK(std::abs(int(soft.back())) < peak(soft) / 20);  // it dies away, no click at the end
  const auto bell = roundBell(44100);
  CHECK(bell.size() == size_t(1.6 * 44100));
  auto energy = [&](double from, double to) {
    double e = 0;
    for (size_t i = size_t(from * 44100); i < size_t(to * 44100); ++i) e += double(bell[i]) * bell[i];
    return e;
  };
  CHECK(energy(0.22, 0.27) > energy(0.16, 0.21));  // the second strike
  CHECK(energy(1.5, 1.6) < energy(0.0, 0.1) / 10);  // then it rings out
}
