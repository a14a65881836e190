// Actuation, observation and contacts of the World.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "engine/joint_angles.h"
#include "engine/observation.h"
#include "engine/world.h"
#include "test_scenes.h"

using namespace sparring;
constexpr double kDeg = std::numbers::pi / 180.0;

namespace {
void stepFor(World& w, double seconds) {
  const int steps = static_cast<int>(std::lround(seconds / w.timestep()));
  for (int i = 0; i < steps; ++i) w.step();
}
std::vector<double> anglesOf(const World& w, int c) {
  std::vector<double> a(w.dofCount(c)), r(w.dofCount(c));
  w.jointAngles(c, a, r);
  return a;
}
}  // namespace

TEST_CASE("the boxer holds its ready pose under gravity", "[world][actuation]") {
  World w(test::ringScene());
  stepFor(w, 1.0);
  const auto angles = anglesOf(w, 0);
  const auto& ready = w.character(0).readyPose;
  for (size_t d = 0; d < ready.size(); ++d) {
    INFO("DOF " << w.character(0).dofNames()[d]);
    CHECK(std::abs(angles[d] - ready[d]) < 3 * kDeg);
  }
  // The guard puts the hands in front of the chest, at about chin height.
  CharacterObservation o;
  observeCharacter(w, 0, o);
  const int hand = w.character(0).effectorIndex("hand_l");
  CHECK(o.localEffectorPositions[hand].x() > 0.15);
  CHECK(o.localEffectorPositions[hand].z() > 0.4);  // relative to the pelvis
}

TEST_CASE("P-controlled joints reach their targets and observed angles use the target convention",
          "[world][actuation]") {
  World w(singleCharacterScene(loadCharacter(assetPath("characters/boxer.json"))));
  const CharacterDef& boxer = w.character(0);
  std::vector<double> targets = boxer.readyPose;
  const int shoulder = boxer.firstDofOfJoint(boxer.jointIndex("shoulder_l"));
  const int elbow = boxer.firstDofOfJoint(boxer.jointIndex("elbow_l"));
  targets[shoulder + 0] = 80 * kDeg;   // raise the arm forward
  targets[shoulder + 1] = 20 * kDeg;   // and out
  targets[shoulder + 2] = -30 * kDeg;  // twisted
  targets[elbow] = 30 * kDeg;
  w.setTargets(0, targets);
  stepFor(w, 1.5);
  // QuickStep's iterative solution leaves a small jitter around the target; judge
  // the settled pose by its mean over half a second.
  std::vector<double> angles(boxer.dofCount(), 0.0);
  const int window = 30;
  for (int i = 0; i < window; ++i) {
    w.step();
    const auto now = anglesOf(w, 0);
    for (size_t d = 0; d < now.size(); ++d) angles[d] += now[d] / window;
  }
  CHECK(angles[shoulder + 0] == Approx(targets[shoulder + 0]).margin(2 * kDeg));
  CHECK(angles[shoulder + 1] == Approx(targets[shoulder + 1]).margin(2 * kDeg));
  CHECK(angles[shoulder + 2] == Approx(targets[shoulder + 2]).margin(2 * kDeg));
  CHECK(angles[elbow] == Approx(targets[elbow]).margin(2 * kDeg));
  // Positive shoulder flexion means forward: the left hand is well in front and high.
  const Eigen::Vector3d hand = w.effectorPosition(0, boxer.effectorIndex("hand_l"));
  CHECK(hand.x() > 0.45);
  CHECK(hand.z() > 1.4);
}

TEST_CASE("targets are clamped to the joint limits", "[world][actuation]") {
  World w(test::ringScene());
  const CharacterDef& boxer = w.character(0);
  w.setTargets(0, std::vector<double>(boxer.dofCount(), 10.0));  // far beyond every upper limit
  int dof = 0;
  for (const auto& j : boxer.joints)
    for (const auto& d : j.dofs) CHECK(w.targets(0)[dof++] == d.hi);
  w.setTargets(0, std::vector<double>(boxer.dofCount(), -10.0));
  dof = 0;
  for (const auto& j : boxer.joints)
    for (const auto& d : j.dofs) CHECK(w.targets(0)[dof++] == d.lo);
  CHECK_THROWS_AS(w.setTargets(0, std::vector<double>(3, 0.0)), std::invalid_argument);
}

TEST_CASE("each DOF driven against its limits stays within them", "[world][actuation]") {
  // One DOF at a time, the others in the ready stance. (Driving all three DOFs of a
  // shoulder to their extremes at once passes near the Euler singularity and is not
  // held to this tolerance: see the closing note of issue 4.)
  const SceneDef scene = singleCharacterScene(loadCharacter(assetPath("characters/boxer.json")));
  const CharacterDef& boxer = scene.characters[0].def;
  const auto names = boxer.dofNames();
  int dof = 0;
  for (const auto& joint : boxer.joints) {
    for (const auto& lim : joint.dofs) {
      for (double beyond : {-10.0, 10.0}) {
        World w(scene);
        std::vector<double> targets = boxer.readyPose;
        targets[dof] = beyond;  // clamped to the limit
        w.setTargets(0, targets);
        double worst = 0;
        for (int step = 0; step < 60; ++step) {
          w.step();
          const double a = anglesOf(w, 0)[dof];
          worst = std::max({worst, a - lim.hi, lim.lo - a});
        }
        INFO(names[dof] << (beyond > 0 ? " at its upper limit" : " at its lower limit"));
        // ODE stops are soft: at full speed a joint overshoots by up to ~4 degrees (elbow).
        CHECK(worst < 5 * kDeg);
      }
      ++dof;
    }
  }
}

TEST_CASE("ball-joint angle rates are the derivatives of the angles", "[observation]") {
  const Eigen::Matrix3d E = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  const Eigen::Matrix3d parent = Eigen::AngleAxisd(-0.9, Eigen::Vector3d(1, 0, 2).normalized()).toRotationMatrix();
  auto rotationAt = [&](double t) {
    const Eigen::Matrix3d M = (Eigen::AngleAxisd(0.5 + 1.5 * t, Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(-0.3 + 0.7 * t, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(1.0 - 2.0 * t, Eigen::Vector3d::UnitZ())).toRotationMatrix();
    return Eigen::Matrix3d(parent * E * M * E.transpose());  // the child, rest relative rotation = I
  };
  const double h = 1e-6;
  const Eigen::Matrix3d W = (rotationAt(h) - rotationAt(-h)) / (2 * h) * rotationAt(0).transpose();
  const Eigen::Vector3d omega(W(2, 1), W(0, 2), W(1, 0));  // world angular velocity of the child
  const auto angles = ballJointAngles(parent, rotationAt(0), E, Eigen::Matrix3d::Identity());
  const Eigen::Vector3d rates = ballJointRates(angles, omega);
  CHECK(rates[0] == Approx(1.5).margin(1e-6));
  CHECK(rates[1] == Approx(0.7).margin(1e-6));
  CHECK(rates[2] == Approx(-2.0).margin(1e-6));
}

TEST_CASE("observed joint rates agree with the motion of a stepped world", "[world][observation]") {
  World w(singleCharacterScene(loadCharacter(assetPath("characters/boxer.json"))));
  std::vector<double> targets = w.character(0).readyPose;
  const int shoulder = w.character(0).firstDofOfJoint(w.character(0).jointIndex("shoulder_r"));
  targets[shoulder] = 70 * kDeg;
  targets[shoulder + 2] = 30 * kDeg;
  w.setTargets(0, targets);
  stepFor(w, 0.3);
  std::vector<double> a0(16), r0(16), a1(16), r1(16);
  w.jointAngles(0, a0, r0);
  w.step();
  w.jointAngles(0, a1, r1);
  for (int d : {0, 2}) {
    const double finiteDifference = (a1[shoulder + d] - a0[shoulder + d]) / w.timestep();
    INFO("DOF " << d << " rates " << r0[shoulder + d] << " -> " << r1[shoulder + d] << ", finite difference "
                << finiteDifference);
    // Semi-implicit Euler: the step moves the angle by (nearly) the new rate.
    CHECK(finiteDifference == Approx(r1[shoulder + d]).margin(0.05 * std::abs(r1[shoulder + d]) + 0.02));
  }
}

TEST_CASE("the Euler decomposition inverts a known rotation", "[observation]") {
  const Eigen::Matrix3d E = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d D = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()) *
                             Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  const Eigen::Matrix3d parent = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  auto a = ballJointAngles(parent, parent * D, E, Eigen::Matrix3d::Identity());
  CHECK(a.angle[0] == Approx(0.3));
  CHECK(a.angle[1] == Approx(-0.5));
  CHECK(a.angle[2] == Approx(1.1));
  CHECK((a.axis[0] - parent.col(0)).norm() < 1e-12);
  CHECK((a.axis[2] - parent * D.col(2)).norm() < 1e-12);  // the last axis is fixed in the child
}

TEST_CASE("a falling sphere reports its ground contact with impulse and approach speed", "[world][contacts]") {
  SceneDef scene = singleCharacterScene(test::sphereCharacter(0.1, 2.0), {0, 0, 0.6});
  World w(scene);
  // Free fall from 0.5 m above touching: about 3.1 m/s at impact.
  const Contact* first = nullptr;
  double speedBefore = 0;
  for (int i = 0; i < 120 && !first; ++i) {
    speedBefore = -w.boneLinearVelocity(0, 0).z();
    w.step();
    if (!w.contacts().empty()) first = &w.contacts().front();
  }
  REQUIRE(first != nullptr);
  CHECK(first->a.character == 0);
  CHECK(first->a.bone == 0);
  CHECK(first->b.isGround());
  CHECK(first->normal.z() == Approx(1.0));
  CHECK(first->approachSpeed == Approx(speedBefore).epsilon(0.05));
  CHECK(first->approachSpeed == Approx(std::sqrt(2 * 9.81 * 0.5)).epsilon(0.1));
  CHECK(first->normalImpulse > 0.5 * 2.0 * speedBefore);  // the impact stops the sphere

  stepFor(w, 1.0);  // at rest: the ground carries the weight
  double impulse = 0;
  for (const auto& c : w.contacts()) impulse += c.normalImpulse;
  CHECK(impulse == Approx(2.0 * 9.81 * w.timestep()).epsilon(0.05));
  CHECK(w.bonePosition(0, 0).z() == Approx(0.1).margin(0.005));
}

TEST_CASE("contacts between characters name both sides", "[world][contacts]") {
  SceneDef scene = singleCharacterScene(test::sphereCharacter(0.1, 1.0), {0, 0, 1});
  scene.characters.push_back({"other", test::sphereCharacter(0.1, 1.0), {0.5, 0, 1}, 0});
  scene.gravity = {0, 0, 0};
  World w(scene);
  dBodySetLinearVel(w.odeBody(0, 0), 3, 0, 0);  // throw the first at the second
  bool touched = false;
  for (int i = 0; i < 60 && !touched; ++i) {
    w.step();
    for (const auto& c : w.contacts()) {
      touched = true;
      CHECK(c.a.character == 0);  // the lower body index is side a
      CHECK(c.b.character == 1);
      CHECK(c.normal.x() == Approx(-1.0).margin(1e-6));  // from b into a
      CHECK(c.approachSpeed == Approx(3.0).epsilon(0.02));
    }
  }
  CHECK(touched);
}

TEST_CASE("self-collision follows the character's rules", "[world][contacts]") {
  for (bool selfCollide : {false, true}) {
    World w(singleCharacterScene(test::foldingChain(selfCollide)));
    // Fold both hinges fully so the tip swings up into the root.
    w.setTargets(0, std::vector<double>{170 * kDeg, 170 * kDeg});
    bool selfContact = false;
    for (int i = 0; i < 240; ++i) {
      w.step();
      for (const auto& c : w.contacts()) selfContact = selfContact || (c.a.character == 0 && c.b.character == 0);
    }
    INFO("self_collision.default = " << selfCollide);
    CHECK(selfContact == selfCollide);
  }
}

TEST_CASE("a free-root character falls and lands on its feet", "[world]") {
  World w(loadScene(assetPath("scenes/field.json")));
  stepFor(w, 2.0);
  CharacterObservation o;
  observeCharacter(w, 0, o);
  CHECK(o.centerOfMass.z() > 0.2);
  CHECK(o.centerOfMass.z() < 0.5);
  bool feetOnGround = false;
  for (const auto& c : w.contacts()) feetOnGround = feetOnGround || c.b.isGround();
  CHECK(feetOnGround);
}

namespace {
// A box of 1 kg as a character of its own.
CharacterDef boxCharacter(const std::string& name) {
  nlohmann::json j = {{"format", "sparring-character"}, {"version", 1}, {"name", name},
                      {"root", {{"bone", "box"}, {"anchored", false}}},
                      {"bones", {{{"name", "box"}, {"shape", {{"type", "box"}, {"size", {0.2, 0.2, 0.2}}}},
                                  {"mass", 1.0}, {"position", {0, 0, 0}}}}},
                      {"joints", nlohmann::json::array()}};
  return parseCharacter(j.dump(), name + " (test)");
}
}  // namespace

TEST_CASE("past the contact limit contacts are dropped and counted, and the world steps on", "[world][contacts]") {
  SceneDef s;
  s.sourceFile = "(many boxes)";
  s.contact.maxPerPair = 4;  // a box on the ground touches at its 4 corners
  const CharacterDef box = boxCharacter("box");
  for (int i = 0; i < 160; ++i)  // 640 corner contacts at rest, over the 512 limit
    s.characters.push_back({"box" + std::to_string(i), box, {0.3 * (i % 16), 0.3 * (i / 16), 0.1}, 0});
  World w(s);
  for (int i = 0; i < 10; ++i) w.step();
  CHECK(static_cast<int>(w.contacts().size()) == World::kMaxContacts);
  CHECK(w.droppedContacts() == 640 - World::kMaxContacts);
  for (int i = 0; i < 60; ++i) w.step();
  for (int c = 0; c < w.characterCount(); ++c) {  // nothing blew up: every box still rests near the ground
    const Eigen::Vector3d p = w.bonePosition(c, 0);
    REQUIRE(p.allFinite());
    CHECK(std::abs(p.z() - 0.1) < 0.05);
  }
  // Below the limit nothing is dropped.
  SceneDef few = s;
  few.characters.resize(10);
  World w2(few);
  for (int i = 0; i < 10; ++i) w2.step();
  CHECK(w2.contacts().size() == 40);
  CHECK(w2.droppedContacts() == 0);
}

TEST_CASE("the solver's iteration count changes the solution, and a clone keeps it", "[world]") {
  const SceneDef scene = loadScene(assetPath("scenes/ring.json"));
  World a(scene), b(scene);
  b.setSolverIterations(3);
  auto swing = [](World& w) {
    std::vector<double> t(w.dofCount(0));
    for (int k = 0; k < 60; ++k) {
      for (size_t d = 0; d < t.size(); ++d) t[d] = 0.7 * std::sin(0.2 * k + d);
      w.setTargets(0, t);
      w.step();
    }
  };
  const WorldState start = a.capture();
  swing(a);
  swing(b);
  CHECK(hashState(a.capture()) != hashState(b.capture()));  // fewer iterations: another solution
  // A clone of the 3-iteration world continues exactly as that world does.
  b.restore(start);
  auto copy = b.clone();
  swing(b);
  swing(*copy);
  CHECK(hashState(b.capture()) == hashState(copy->capture()));
}

TEST_CASE("a universal joint drives both of its axes to their targets, right-handed", "[world][actuation]") {
  // An arm hanging from an anchored block on a universal joint: first about x (fixed in
  // the block), then about y (fixed in the arm).
  nlohmann::json j = {
      {"format", "sparring-character"}, {"version", 1}, {"name", "pendulum"},
      {"root", {{"bone", "base"}, {"anchored", true}}},
      {"bones",
       {{{"name", "base"}, {"shape", {{"type", "box"}, {"size", {0.2, 0.2, 0.2}}}}, {"mass", 5.0}, {"position", {0, 0, 1.6}}},
        {{"name", "arm"}, {"shape", {{"type", "capsule"}, {"radius", 0.04}, {"length", 0.4}}}, {"mass", 1.0},
         {"position", {0, 0, 1.25}}}}},
      {"joints",
       {{{"name", "hip"}, {"type", "universal"}, {"parent", "base"}, {"child", "arm"}, {"anchor", {0, 0, 1.5}},
         {"axes", {{1, 0, 0}, {0, 1, 0}}}, {"limits_deg", {{-60, 60}, {-60, 60}}}, {"max_torque", 60}, {"gain", 10}}}}};
  World w(singleCharacterScene(parseCharacter(j.dump(), "universal (test)")));
  REQUIRE(w.dofCount(0) == 2);
  const std::vector<double> targets{30 * kDeg, -20 * kDeg};
  w.setTargets(0, targets);
  stepFor(w, 2.0);
  const auto angles = anglesOf(w, 0);
  CHECK(angles[0] == Approx(targets[0]).margin(2 * kDeg));
  CHECK(angles[1] == Approx(targets[1]).margin(2 * kDeg));
  // Right-hand rule: +30 deg about x swings the hanging arm toward +y, -20 deg about
  // its own y toward -x.
  const Eigen::Vector3d arm = w.bonePosition(0, 1) - Eigen::Vector3d(0, 0, 1.5);
  const Eigen::Vector3d expected =
      (Eigen::AngleAxisd(targets[0], Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(targets[1], Eigen::Vector3d::UnitY()))
          .toRotationMatrix() * Eigen::Vector3d(0, 0, -0.25);
  CHECK((arm - expected).norm() < 0.02);
  // Beyond the limits the targets are clamped and the stops hold.
  w.setTargets(0, std::vector<double>{120 * kDeg, -120 * kDeg});
  stepFor(w, 2.0);
  const auto held = anglesOf(w, 0);
  CHECK(held[0] <= 61 * kDeg);
  CHECK(held[1] >= -61 * kDeg);
}
