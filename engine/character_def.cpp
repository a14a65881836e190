#include "engine/character_def.h"

#include <cmath>
#include <map>
#include <numbers>

#include "engine/json_fields.h"

namespace sparring {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

ShapeDef parseShape(const JsonField& f) {
  f.requireObject();
  ShapeDef s;
  std::string type = f["type"].string();
  if (type == "capsule") {
    f.allowOnlyKeys({"type", "radius", "length"});
    s.type = ShapeType::Capsule;
    s.radius = f["radius"].positiveNumber();
    s.length = f["length"].positiveNumber();
  } else if (type == "sphere") {
    f.allowOnlyKeys({"type", "radius"});
    s.type = ShapeType::Sphere;
    s.radius = f["radius"].positiveNumber();
  } else if (type == "box") {
    f.allowOnlyKeys({"type", "size"});
    s.type = ShapeType::Box;
    auto size = f["size"];
    s.size = size.vec3();
    if (s.size.minCoeff() <= 0) size.fail("every edge length must be positive");
  } else {
    f["type"].fail("unknown shape type '" + type + "' (expected capsule, box or sphere)");
  }
  return s;
}

Eigen::Quaterniond parseRotation(const JsonField& f) {
  f.allowOnlyKeys({"axis", "deg"});
  Eigen::Vector3d axis = f["axis"].vec3();
  if (axis.norm() < 1e-9) f["axis"].fail("axis must not be zero");
  return Eigen::Quaterniond(Eigen::AngleAxisd(f["deg"].number() * kDeg, axis.normalized()));
}

JointType parseJointType(const JsonField& f) {
  std::string t = f.string();
  if (t == "ball") return JointType::Ball;
  if (t == "hinge") return JointType::Hinge;
  if (t == "universal") return JointType::Universal;
  if (t == "fixed") return JointType::Fixed;
  f.fail("unknown joint type '" + t + "' (expected ball, hinge, universal or fixed)");
}

int lookupBone(const CharacterDef& c, const JsonField& f) {
  std::string name = f.string();
  int index = c.boneIndex(name);
  if (index < 0) f.fail("no bone named '" + name + "'");
  return index;
}

// A per-DOF list given either as one value for all DOFs or one value per DOF.
std::vector<double> perDof(const JsonField& f, int dofs, bool positive) {
  std::vector<double> out;
  if (f.raw().is_array()) {
    auto e = f.elements();
    if (static_cast<int>(e.size()) != dofs)
      f.fail("expected " + std::to_string(dofs) + " values (one per DOF), found " + std::to_string(e.size()));
    for (auto& v : e) out.push_back(positive ? v.positiveNumber() : v.number());
  } else {
    out.assign(dofs, positive ? f.positiveNumber() : f.number());
  }
  return out;
}

JointDef parseJoint(const CharacterDef& c, const JsonField& f) {
  f.allowOnlyKeys({"name", "type", "parent", "child", "anchor", "axes", "limits_deg", "max_torque", "gain", "max_speed"});
  JointDef j;
  j.name = f["name"].string();
  j.type = parseJointType(f["type"]);
  j.parent = lookupBone(c, f["parent"]);
  j.child = lookupBone(c, f["child"]);
  if (j.parent == j.child) f["child"].fail("a joint cannot connect a bone to itself");
  j.anchor = f["anchor"].vec3();
  int dofs = dofCountOf(j.type);
  if (dofs == 0) {
    for (const char* k : {"axes", "limits_deg", "max_torque", "gain", "max_speed"})
      if (f.has(k)) f[k].fail("a fixed joint has no DOFs, so this field does not apply");
    return j;
  }
  auto axes = f["axes"].elements();
  int expectedAxes = j.type == JointType::Ball ? 3 : dofs;
  if (static_cast<int>(axes.size()) != expectedAxes)
    f["axes"].fail("a " + f["type"].string() + " joint needs " + std::to_string(expectedAxes) + " axes, found " +
                   std::to_string(axes.size()));
  for (auto& a : axes) {
    Eigen::Vector3d v = a.vec3();
    if (v.norm() < 1e-9) a.fail("axis must not be zero");
    j.axes.push_back(v.normalized());
  }
  for (size_t a = 0; a < j.axes.size(); ++a)
    for (size_t b = a + 1; b < j.axes.size(); ++b)
      if (std::abs(j.axes[a].dot(j.axes[b])) > 1e-6) f["axes"].fail("axes must be perpendicular to each other");
  if (j.type == JointType::Ball && j.axes[0].cross(j.axes[1]).dot(j.axes[2]) < 0)
    f["axes"].fail("ball joint axes must form a right-handed frame (axes[0] x axes[1] = axes[2])");

  auto limits = f["limits_deg"].elements();
  if (static_cast<int>(limits.size()) != dofs)
    f["limits_deg"].fail("expected " + std::to_string(dofs) + " [min, max] pairs, found " + std::to_string(limits.size()));
  auto torques = perDof(f["max_torque"], dofs, true);
  for (int d = 0; d < dofs; ++d) {
    auto pair = limits[d].elements();
    if (pair.size() != 2) limits[d].fail("expected [min, max]");
    DofDef dof{pair[0].number() * kDeg, pair[1].number() * kDeg, torques[d]};
    if (dof.lo > dof.hi) limits[d].fail("min is greater than max");
    // Angles wrap at +-180: a stop closer than 10 degrees to it can be overrun into the wrap.
    if (dof.lo < -170 * kDeg || dof.hi > 170 * kDeg) limits[d].fail("limits must lie within [-170, 170] degrees");
    // The middle angle of an intrinsic Euler decomposition is singular at +-90 deg, and
    // near it the first and last axes almost align: keep well away.
    if (j.type == JointType::Ball && d == 1 && (dof.lo < -80 * kDeg || dof.hi > 80 * kDeg))
      limits[d].fail("the middle DOF of a ball joint must stay within [-80, 80] degrees");
    j.dofs.push_back(dof);
  }
  j.gain = f["gain"].positiveNumber();
  j.maxSpeed = f.positiveNumber("max_speed", j.maxSpeed);
  return j;
}

void checkTree(CharacterDef& c, const JsonField& jointsField) {
  std::vector<int> parentOf(c.bones.size(), -1);
  auto jf = jointsField.elements();
  for (size_t i = 0; i < c.joints.size(); ++i) {
    const auto& j = c.joints[i];
    if (j.child == c.rootBone) jf[i]["child"].fail("the root bone cannot be a joint's child");
    if (parentOf[j.child] >= 0) jf[i]["child"].fail("bone '" + c.bones[j.child].name + "' already has a parent joint; the skeleton must be a tree");
    parentOf[j.child] = j.parent;
  }
  for (size_t b = 0; b < c.bones.size(); ++b) {
    if (static_cast<int>(b) == c.rootBone) continue;
    // Walk to the root; more steps than bones means a cycle.
    int at = static_cast<int>(b), steps = 0;
    while (at != c.rootBone && at >= 0 && steps <= static_cast<int>(c.bones.size())) at = parentOf[at], ++steps;
    if (at != c.rootBone)
      jointsField.fail("bone '" + c.bones[b].name + "' is not connected to the root '" + c.bones[c.rootBone].name +
                       "' (the skeleton must be one tree)");
  }
}

void parseSelfCollision(CharacterDef& c, const JsonField& doc) {
  size_t n = c.bones.size();
  bool byDefault = false;
  std::vector<std::pair<int, int>> exceptions;
  if (auto f = doc.optional("self_collision")) {
    f->allowOnlyKeys({"default", "except"});
    byDefault = (*f)["default"].boolean();
    if (auto ex = f->optional("except")) {
      for (auto& pair : ex->elements()) {
        auto names = pair.elements();
        if (names.size() != 2) pair.fail("expected a pair of bone names");
        exceptions.emplace_back(lookupBone(c, names[0]), lookupBone(c, names[1]));
      }
    }
  }
  c.selfCollide.assign(n * n, byDefault);
  for (auto [a, b] : exceptions) c.selfCollide[a * n + b] = c.selfCollide[b * n + a] = !byDefault;
  // Bones joined by a joint overlap at the anchor by construction: never collide them.
  for (const auto& j : c.joints) c.selfCollide[j.parent * n + j.child] = c.selfCollide[j.child * n + j.parent] = false;
  for (size_t a = 0; a < n; ++a) c.selfCollide[a * n + a] = false;
}

void parseReadyPose(CharacterDef& c, const JsonField& doc) {
  c.readyPose.assign(c.dofCount(), 0.0);
  auto f = doc.optional("ready_pose_deg");
  if (!f) return;
  f->requireObject();
  for (const auto& item : f->raw().items()) {
    JsonField entry(item.value(), f->file(), f->path() + "." + item.key());
    int j = c.jointIndex(item.key());
    if (j < 0) entry.fail("no joint named '" + item.key() + "'");
    const auto& joint = c.joints[j];
    int first = c.firstDofOfJoint(j), dofs = dofCountOf(joint.type);
    auto values = entry.numbers();
    if (static_cast<int>(values.size()) != dofs)
      entry.fail("expected " + std::to_string(dofs) + " angles, found " + std::to_string(values.size()));
    for (int d = 0; d < dofs; ++d) {
      double v = values[d] * kDeg;
      if (v < joint.dofs[d].lo - 1e-9 || v > joint.dofs[d].hi + 1e-9)
        entry.fail("angle " + std::to_string(values[d]) + " of DOF " + std::to_string(d) + " is outside the joint's limits");
      c.readyPose[first + d] = v;
    }
  }
}

constexpr double kDefaultAngleToleranceDeg = 10;

void parseLocomotion(CharacterDef& c, const JsonField& doc) {
  c.locomotion.angleTolerance.assign(c.bones.size(), kDefaultAngleToleranceDeg * kDeg);
  auto f = doc.optional("locomotion");
  if (!f) return;
  f->allowOnlyKeys({"feet", "fall_bones", "angle_tolerance_deg"});
  LocomotionDef& l = c.locomotion;
  l.present = true;
  if (c.effectors.empty()) f->fail("a locomotion character needs effectors (its end effectors, e.g. feet)");
  for (auto& foot : (*f)["feet"].elements(1)) {
    const std::string name = foot.string();
    const int e = c.effectorIndex(name);
    if (e < 0) foot.fail("no effector named '" + name + "' (feet name effectors)");
    l.feet.push_back(e);
  }
  for (auto& bone : (*f)["fall_bones"].elements(1)) l.fallBones.push_back(lookupBone(c, bone));
  if (auto tol = f->optional("angle_tolerance_deg")) {
    tol->requireObject();
    for (const auto& item : tol->raw().items()) {
      JsonField entry(item.value(), tol->file(), tol->path() + "." + item.key());
      const int b = c.boneIndex(item.key());
      if (b < 0) entry.fail("no bone named '" + item.key() + "'");
      const double deg = entry.positiveNumber();
      if (deg > 180) entry.fail("a tolerance above 180 degrees means nothing");
      l.angleTolerance[b] = deg * kDeg;
    }
  }
}

}  // namespace

int dofCountOf(JointType type) {
  switch (type) {
    case JointType::Ball: return 3;
    case JointType::Hinge: return 1;
    case JointType::Universal: return 2;
    case JointType::Fixed: return 0;
  }
  return 0;
}

int CharacterDef::dofCount() const {
  int n = 0;
  for (const auto& j : joints) n += dofCountOf(j.type);
  return n;
}

std::vector<std::string> CharacterDef::dofNames() const {
  std::vector<std::string> names;
  for (const auto& j : joints) {
    int d = dofCountOf(j.type);
    for (int i = 0; i < d; ++i) names.push_back(d == 1 ? j.name : j.name + "." + std::to_string(i));
  }
  return names;
}

int CharacterDef::boneIndex(const std::string& n) const {
  for (size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == n) return static_cast<int>(i);
  return -1;
}

int CharacterDef::effectorIndex(const std::string& n) const {
  for (size_t i = 0; i < effectors.size(); ++i)
    if (effectors[i].name == n) return static_cast<int>(i);
  return -1;
}

int CharacterDef::jointIndex(const std::string& n) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == n) return static_cast<int>(i);
  return -1;
}

int CharacterDef::firstDofOfJoint(int joint) const {
  int n = 0;
  for (int i = 0; i < joint; ++i) n += dofCountOf(joints[i].type);
  return n;
}

double CharacterDef::totalMass() const {
  double m = 0;
  for (const auto& b : bones) m += b.mass;
  return m;
}

CharacterDef parseCharacter(const std::string& text, const std::string& source) {
  nlohmann::json json = JsonField::parseDocument(text, source);
  JsonField doc(json, source, "");
  doc.requireFormat("sparring-character");
  doc.allowOnlyKeys({"format", "version", "name", "root", "bones", "joints", "effectors", "ready_pose_deg",
                     "self_collision", "locomotion", "description"});

  CharacterDef c;
  c.sourceFile = source;
  c.name = doc["name"].string();

  auto bonesField = doc["bones"];
  for (auto& bf : bonesField.elements(1)) {
    bf.allowOnlyKeys({"name", "shape", "mass", "position", "rotation"});
    BoneDef b;
    b.name = bf["name"].string();
    if (b.name.empty()) bf["name"].fail("must not be empty");
    if (c.boneIndex(b.name) >= 0) bf["name"].fail("duplicate bone name '" + b.name + "'");
    b.shape = parseShape(bf["shape"]);
    b.mass = bf["mass"].positiveNumber();
    b.position = bf["position"].vec3();
    if (auto r = bf.optional("rotation")) b.rotation = parseRotation(*r);
    c.bones.push_back(b);
  }

  auto root = doc["root"];
  root.allowOnlyKeys({"bone", "anchored", "planar"});
  c.rootBone = lookupBone(c, root["bone"]);
  c.rootAnchored = root["anchored"].boolean();
  c.rootPlanar = root.boolean("planar", false);
  if (c.rootPlanar && c.rootAnchored) root["planar"].fail("an anchored root cannot also be planar");

  auto jointsField = doc["joints"];
  for (auto& jf : jointsField.elements()) {
    JointDef j = parseJoint(c, jf);
    if (c.jointIndex(j.name) >= 0) jf["name"].fail("duplicate joint name '" + j.name + "'");
    c.joints.push_back(std::move(j));
  }
  checkTree(c, jointsField);

  if (auto ef = doc.optional("effectors")) {
    for (auto& e : ef->elements()) {
      e.allowOnlyKeys({"name", "bone", "offset"});
      EffectorDef d;
      d.name = e["name"].string();
      if (c.effectorIndex(d.name) >= 0) e["name"].fail("duplicate effector name '" + d.name + "'");
      d.bone = lookupBone(c, e["bone"]);
      if (auto o = e.optional("offset")) d.offset = o->vec3();
      c.effectors.push_back(d);
    }
  }
  parseSelfCollision(c, doc);
  parseReadyPose(c, doc);
  parseLocomotion(c, doc);
  return c;
}

CharacterDef loadCharacter(const std::string& path) { return parseCharacter(JsonField::readFile(path), path); }

}  // namespace sparring
