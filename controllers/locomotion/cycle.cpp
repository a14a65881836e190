#include "controllers/locomotion/cycle.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/json_fields.h"

namespace sparring {

using nlohmann::json;

double headingOf(const Eigen::Matrix3d& r) { return std::atan2(r(1, 0), r(0, 0)); }

CycleRecorder::CycleRecorder(const World& world, int character, int maxFrames, double positionTolerance)
    : character_(character), maxFrames_(maxFrames), tolerance_(positionTolerance) {
  const CharacterDef& def = world.character(character);
  if (def.effectors.empty())
    throw std::invalid_argument("character '" + def.name + "' has no end effectors: no cycle can be detected");
  cycle_.character = def.name;
  cycle_.rateHz = 1.0 / world.timestep();
  cycle_.bones = static_cast<int>(def.bones.size());
  cycle_.effectors = static_cast<int>(def.effectors.size());
  cycle_.dofs = world.dofCount(character);
}

CycleFrame CycleRecorder::frame(const World& w) const {
  const CharacterDef& def = w.character(character_);
  CycleFrame f;
  w.capture(f.state);
  const int root = def.rootBone;
  // The character's heading: where its rest-pose forward (+x) points now. (Not the root
  // bone's own x axis: the wolf's pelvis capsule lies along the body, so its x axis is
  // vertical and its ground heading is noise.)
  const Eigen::Matrix3d facing = w.boneRotation(character_, root) * def.bones[root].rotation.toRotationMatrix().transpose();
  const Eigen::Quaterniond unturn(Eigen::AngleAxisd(-headingOf(facing), Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d rootPosition = w.bonePosition(character_, root);
  for (int b = 0; b < static_cast<int>(def.bones.size()); ++b) {
    f.boneRotation.push_back((unturn * Eigen::Quaterniond(w.boneRotation(character_, b))).normalized());
    f.boneAngularVelocity.push_back(unturn * w.boneAngularVelocity(character_, b));
  }
  for (int e = 0; e < static_cast<int>(def.effectors.size()); ++e) {
    f.effectorPosition.push_back(unturn * (w.effectorPosition(character_, e) - rootPosition));
    f.effectorVelocity.push_back(Eigen::Vector3d::Zero());
  }
  f.com = w.centerOfMass(character_);
  return f;
}

int CycleRecorder::score(const CycleFrame& a, const CycleFrame& b) const {
  int s = 0;
  for (size_t e = 0; e < a.effectorPosition.size(); ++e) {
    s += (a.effectorPosition[e] - b.effectorPosition[e]).norm() < tolerance_;
    s += a.effectorVelocity[e].dot(b.effectorVelocity[e]) > 0;
  }
  return s;
}

bool CycleRecorder::add(const World& w) {
  if (complete_) return true;
  CycleFrame f = frame(w);
  std::vector<CycleFrame>& frames = cycle_.frames;
  if (!frames.empty()) {
    const CycleFrame& last = frames.back();
    for (size_t e = 0; e < f.effectorPosition.size(); ++e)
      f.effectorVelocity[e] = 0.3 * last.effectorVelocity[e] + 0.7 * (f.effectorPosition[e] - last.effectorPosition[e]);
  }
  if (static_cast<int>(frames.size()) >= 10) {
    lastScore_ = score(frames.front(), f);
    if (lastScore_ >= 2 * cycle_.effectors - 1) return complete_ = true;
  }
  if (static_cast<int>(frames.size()) >= maxFrames_) {
    // No repeat of the first frame within maxFrames: start over from this one.
    ++restarts_;
    frames.clear();
  }
  if (frames.empty()) origin_ = f.com.head<2>();
  f.com.head<2>() -= origin_;
  frames.push_back(std::move(f));
  return false;
}

namespace {

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json quat(const Eigen::Quaterniond& q) { return json::array({q.w(), q.x(), q.y(), q.z()}); }

json stateJson(const WorldState& s) {
  json bodies = json::array();
  for (const BodyState& b : s.bodies) {
    bodies.push_back({{"p", std::vector<double>(b.position, b.position + 3)},
                      {"q", std::vector<double>(b.quaternion, b.quaternion + 4)},
                      {"r", std::vector<double>(b.rotation, b.rotation + 12)},
                      {"v", std::vector<double>(b.linearVelocity, b.linearVelocity + 3)},
                      {"w", std::vector<double>(b.angularVelocity, b.angularVelocity + 3)}});
  }
  return {{"step", s.stepCount}, {"solver_seed", s.solverSeed}, {"bodies", bodies}, {"targets", s.targets}};
}

void fill(const JsonField& f, double* out, size_t n) {
  const std::vector<double> v = f.numbers();
  if (v.size() != n) f.fail("expected " + std::to_string(n) + " numbers, found " + std::to_string(v.size()));
  std::copy(v.begin(), v.end(), out);
}

Eigen::Vector3d readVec(const JsonField& f) { return f.vec3(); }
Eigen::Quaterniond readQuat(const JsonField& f) {
  double q[4];
  fill(f, q, 4);
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
}

WorldState readState(const JsonField& f) {
  f.allowOnlyKeys({"step", "solver_seed", "bodies", "targets"});
  WorldState s;
  const double step = f["step"].nonNegativeNumber();
  s.stepCount = static_cast<uint64_t>(step);
  const double seed = f["solver_seed"].nonNegativeNumber();
  if (seed > 4294967295.0) f["solver_seed"].fail("must fit in 32 bits");
  s.solverSeed = static_cast<uint32_t>(seed);
  for (auto& b : f["bodies"].elements(1)) {
    b.allowOnlyKeys({"p", "q", "r", "v", "w"});
    BodyState body;
    fill(b["p"], body.position, 3);
    fill(b["q"], body.quaternion, 4);
    fill(b["r"], body.rotation, 12);
    fill(b["v"], body.linearVelocity, 3);
    fill(b["w"], body.angularVelocity, 3);
    s.bodies.push_back(body);
  }
  s.targets = f["targets"].numbers();
  return s;
}

}  // namespace

void saveCycle(const Cycle& c, const std::string& path) {
  json frames = json::array();
  for (const CycleFrame& f : c.frames) {
    json bones = json::array(), effectors = json::array();
    for (size_t b = 0; b < f.boneRotation.size(); ++b)
      bones.push_back({{"rotation", quat(f.boneRotation[b])}, {"angular_velocity", vec(f.boneAngularVelocity[b])}});
    for (size_t e = 0; e < f.effectorPosition.size(); ++e)
      effectors.push_back({{"position", vec(f.effectorPosition[e])}, {"velocity", vec(f.effectorVelocity[e])}});
    frames.push_back({{"world_state", stateJson(f.state)}, {"bones", bones}, {"effectors", effectors}, {"com", vec(f.com)}});
  }
  json doc = {{"format", "sparring-cycle"}, {"version", 1},     {"character", c.character}, {"rate_hz", c.rateHz},
              {"bones", c.bones},           {"effectors", c.effectors}, {"dofs", c.dofs},   {"frames", frames}};
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << doc.dump(1) << "\n";
  if (!out) throw std::runtime_error("writing " + path + " failed");
}

Cycle loadCycle(const std::string& path) {
  const json doc = JsonField::parseDocument(JsonField::readFile(path), path);
  JsonField root(doc, path, "");
  root.requireFormat("sparring-cycle");
  root.allowOnlyKeys({"format", "version", "character", "rate_hz", "bones", "effectors", "dofs", "frames"});
  Cycle c;
  c.character = root["character"].string();
  c.rateHz = root["rate_hz"].positiveNumber();
  c.bones = root["bones"].integer();
  c.effectors = root["effectors"].integer();
  c.dofs = root["dofs"].integer();
  if (c.bones < 1) root["bones"].fail("must be at least 1");
  if (c.effectors < 1) root["effectors"].fail("must be at least 1");
  if (c.dofs < 0) root["dofs"].fail("must not be negative");
  for (auto& ff : root["frames"].elements(2)) {
    ff.allowOnlyKeys({"world_state", "bones", "effectors", "com"});
    CycleFrame f;
    f.state = readState(ff["world_state"]);
    if (static_cast<int>(f.state.targets.size()) < c.dofs) ff["world_state"]["targets"].fail("fewer targets than the cycle's DOFs");
    auto bones = ff["bones"].elements();
    if (static_cast<int>(bones.size()) != c.bones)
      ff["bones"].fail("expected " + std::to_string(c.bones) + " bones, found " + std::to_string(bones.size()));
    for (auto& b : bones) {
      b.allowOnlyKeys({"rotation", "angular_velocity"});
      f.boneRotation.push_back(readQuat(b["rotation"]));
      if (std::abs(f.boneRotation.back().norm() - 1) > 1e-6) b["rotation"].fail("not a unit quaternion");
      f.boneAngularVelocity.push_back(readVec(b["angular_velocity"]));
    }
    auto effectors = ff["effectors"].elements();
    if (static_cast<int>(effectors.size()) != c.effectors)
      ff["effectors"].fail("expected " + std::to_string(c.effectors) + " effectors, found " + std::to_string(effectors.size()));
    for (auto& e : effectors) {
      e.allowOnlyKeys({"position", "velocity"});
      f.effectorPosition.push_back(readVec(e["position"]));
      f.effectorVelocity.push_back(readVec(e["velocity"]));
    }
    f.com = readVec(ff["com"]);
    c.frames.push_back(std::move(f));
  }
  return c;
}

void checkCycleFits(const Cycle& c, const World& w, int character, const std::string& path) {
  const CharacterDef& def = w.character(character);
  auto fail = [&](const std::string& field, const std::string& problem) { throw AssetError(path, field, problem); };
  if (c.character != def.name) fail("character", "the cycle is of '" + c.character + "', not of '" + def.name + "'");
  if (c.bones != static_cast<int>(def.bones.size()))
    fail("bones", std::to_string(c.bones) + " bones, but '" + def.name + "' has " + std::to_string(def.bones.size()));
  if (c.dofs != w.dofCount(character))
    fail("dofs", std::to_string(c.dofs) + " DOFs, but '" + def.name + "' has " + std::to_string(w.dofCount(character)));
  if (c.effectors != static_cast<int>(def.effectors.size())) fail("effectors", "the character has another effector count");
  for (size_t i = 0; i < c.frames.size(); ++i) {
    const WorldState& s = c.frames[i].state;
    if (static_cast<int>(s.bodies.size()) != w.bodyCount() || s.targets.size() != w.capture().targets.size())
      fail("frames[" + std::to_string(i) + "].world_state", "the state is of another scene (body or DOF count differs)");
  }
}

}  // namespace sparring
