#include "controllers/learning/locomotion_env.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "engine/json_fields.h"
#include "engine/scene_def.h"
#include "controllers/learning/target_actions.h"

namespace sparring {

namespace {
constexpr double kDeg = M_PI / 180;
double clip10(double v) { return std::clamp(v, -10.0, 10.0); }
}  // namespace

LocomotionSpec loadLocomotionSpec(const std::string& path) {
  const auto doc = JsonField::parseDocument(JsonField::readFile(path), path);
  JsonField f(doc, path, "");
  f.requireFormat("sparring-env");
  f.allowOnlyKeys({"format", "version", "name", "description", "scene", "frame_skip", "max_steps", "reward", "healthy", "reset_noise", "tasks"});
  LocomotionSpec s;
  s.name = f["name"].string();
  s.sceneFile = (std::filesystem::path(path).parent_path() / f["scene"].string()).string();
  if (!std::filesystem::exists(s.sceneFile)) f["scene"].fail("file not found: " + s.sceneFile);
  s.frameSkip = f.integer("frame_skip", s.frameSkip);
  if (s.frameSkip < 1 || s.frameSkip > 100) f["frame_skip"].fail("must be between 1 and 100");
  s.maxSteps = f.integer("max_steps", s.maxSteps);
  if (s.maxSteps < 1 || s.maxSteps > 1000000) f["max_steps"].fail("must be between 1 and 1000000");
  if (auto r = f.optional("reward")) {
    r->allowOnlyKeys({"forward", "alive", "control"});
    s.forwardWeight = r->number("forward", s.forwardWeight);
    s.aliveBonus = r->number("alive", s.aliveBonus);
    if (r->has("control")) s.controlWeight = (*r)["control"].nonNegativeNumber();
  }
  if (auto h = f.optional("healthy")) {
    h->allowOnlyKeys({"min_height", "max_height", "max_pitch_deg"});
    s.minHeight = h->number("min_height", s.minHeight);
    s.maxHeight = h->number("max_height", s.maxHeight);
    if (s.minHeight >= s.maxHeight) (*h)["max_height"].fail("must exceed min_height");
    if (h->has("max_pitch_deg")) s.maxPitch = (*h)["max_pitch_deg"].positiveNumber() * kDeg;
  }
  if (f.has("reset_noise")) s.resetNoise = f["reset_noise"].nonNegativeNumber();
  if (auto t = f.optional("tasks")) {
    t->allowOnlyKeys({"bonus_per_observation", "standup_pitch_deg", "standup_lift"});
    if (t->has("bonus_per_observation")) s.taskBonusPerObservation = (*t)["bonus_per_observation"].positiveNumber();
    s.standupPitchDeg = t->number("standup_pitch_deg", s.standupPitchDeg);
    s.standupLift = t->number("standup_lift", s.standupLift);
  }
  return s;
}

LocomotionTask parseLocomotionTask(const std::string& name) {
  if (name.empty() || name == "default") return LocomotionTask::Default;
  if (name == "walk") return LocomotionTask::Walk;
  if (name == "run") return LocomotionTask::Run;
  if (name == "walkbwd") return LocomotionTask::WalkBackward;
  if (name == "balance") return LocomotionTask::Balance;
  if (name == "standup") return LocomotionTask::StandUp;
  throw std::invalid_argument("unknown task '" + name + "' (known: default, walk, run, walkbwd, balance, standup)");
}

LocomotionEnv::LocomotionEnv(const LocomotionSpec& spec) : loco_(spec) {
  SceneDef scene = loadScene(spec.sceneFile);
  if (scene.characters.size() != 1) throw AssetError(spec.sceneFile, "characters", "a locomotion scene holds exactly one character");
  world_ = std::make_unique<World>(scene);
  const CharacterDef& c = world_->character(0);
  planar_ = c.rootPlanar;
  root_ = c.rootBone;
  dofs_ = c.dofCount();
  for (const JointDef& j : c.joints)
    for (const DofDef& d : j.dofs) lo_.push_back(d.lo), hi_.push_back(d.hi), maxTorque_.push_back(d.maxTorque);
  torques_.assign(dofs_, 0.0);
  // Action 0 is the ready pose (the rest pose unless the character names one).
  ready_ = c.readyPose.empty() ? std::vector<double>(dofs_, 0.0) : c.readyPose;
  for (int d = 0; d < dofs_; ++d) ready_[d] = std::clamp(ready_[d], lo_[d], hi_[d]);
  targets_.assign(dofs_, 0.0);
  angles_.assign(dofs_, 0.0);
  rates_.assign(dofs_, 0.0);
  rest_ = world_->capture();
  restPose_ = currentPose(*world_, 0);
  restRotation_ = world_->boneRotation(0, root_);
  spec_.name = spec.name;
  spec_.actions = dofs_;
  spec_.low = Eigen::VectorXd::Constant(dofs_, -1);
  spec_.high = Eigen::VectorXd::Constant(dofs_, 1);
  spec_.maxSteps = spec.maxSteps;
  spec_.stepSeconds = spec.frameSkip * world_->timestep();
  spec_.observations = planar_ ? 2 + dofs_ + 3 + dofs_ : 5 + dofs_ + 6 + dofs_;
  restHeight_ = world_->bonePosition(0, root_).z();
  if (spec.task != LocomotionTask::Default) {
    const int n = spec_.observations, vx = (planar_ ? 2 : 5) + dofs_;
    taskTarget_.resize(n);
    observe(taskTarget_);
    taskWeights_ = Eigen::VectorXd::Ones(n);
    switch (spec.task) {
      case LocomotionTask::Walk: taskTarget_[vx] = 1, taskWeights_[vx] = 50; break;
      case LocomotionTask::Run: taskTarget_[vx] = 4, taskWeights_[vx] = 100; break;
      case LocomotionTask::WalkBackward: taskTarget_[vx] = -1, taskWeights_[vx] = 50; break;
      case LocomotionTask::StandUp: taskWeights_.head(planar_ ? 2 : 5).setConstant(50); break;
      default: break;
    }
    taskStart_ = restPose_;
    taskStart_.rootRotation = Eigen::AngleAxisd(spec.standupPitchDeg * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                              restPose_.rootRotation;
    taskStart_.rootPosition.z() += spec.standupLift;
    // Our characters' sizes are not MuJoCo's: a start in the ground rises until it is out.
    for (int k = 0; k < 200; ++k, taskStart_.rootPosition.z() += 0.01) {
      setPose(*world_, 0, taskStart_);
      if (!world_->touchesGround(0)) break;
    }
    world_->restore(rest_);
  }
}

double LocomotionEnv::taskReward(const Eigen::Ref<const Eigen::VectorXd>& o, double control, bool& terminated) const {
  const double cost = (taskWeights_.array() * (o - taskTarget_).array()).square().sum() / taskWeights_.squaredNorm();
  const double r = -cost - 0.01 * control / dofs_;
  if (loco_.task == LocomotionTask::StandUp) {
    terminated = false;
    return r;
  }
  terminated = world_->bonePosition(0, root_).z() < restHeight_ - 0.2;
  const double bonus = loco_.taskBonusPerObservation * spec_.observations;
  return std::max(0.0, (bonus + r) / bonus * spec_.stepSeconds);
}

double LocomotionEnv::pitch() const {
  const Eigen::Matrix3d m = world_->boneRotation(0, root_) * restRotation_.transpose();
  if (planar_) return std::atan2(m(0, 2), m(0, 0));  // turn about y
  return std::acos(std::clamp(m(2, 2), -1.0, 1.0));   // tilt of the up axis
}

bool LocomotionEnv::healthy() const {
  const double z = world_->bonePosition(0, root_).z();
  return z >= loco_.minHeight && z <= loco_.maxHeight && std::abs(pitch()) <= loco_.maxPitch;
}

void LocomotionEnv::observe(Eigen::Ref<Eigen::VectorXd> o) const {
  const World& w = *world_;
  w.jointAngles(0, angles_, rates_);
  const Eigen::Vector3d p = w.bonePosition(0, root_), v = w.boneLinearVelocity(0, root_), av = w.boneAngularVelocity(0, root_);
  int k = 0;
  o[k++] = p.z();
  if (planar_) {
    o[k++] = pitch();
  } else {
    const Eigen::Quaterniond q(w.boneRotation(0, root_) * restRotation_.transpose());
    o[k++] = q.w(), o[k++] = q.x(), o[k++] = q.y(), o[k++] = q.z();
  }
  for (int d = 0; d < dofs_; ++d) o[k++] = angles_[d];
  if (planar_) {
    o[k++] = clip10(v.x()), o[k++] = clip10(v.z()), o[k++] = clip10(av.y());
  } else {
    for (int i = 0; i < 3; ++i) o[k++] = clip10(v[i]);
    for (int i = 0; i < 3; ++i) o[k++] = clip10(av[i]);
  }
  for (int d = 0; d < dofs_; ++d) o[k++] = clip10(rates_[d]);
}

void LocomotionEnv::reset(uint64_t seed, Eigen::Ref<Eigen::VectorXd> observation) {
  world_->restore(rest_);
  queuedPush_.setZero();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-loco_.resetNoise, loco_.resetNoise);
  for (int b = 0; b < static_cast<int>(world_->character(0).bones.size()); ++b) {
    dBodyID body = world_->odeBody(0, b);
    const dReal* v = dBodyGetLinearVel(body);
    const dReal* w = dBodyGetAngularVel(body);
    dBodySetLinearVel(body, v[0] + u(rng), v[1] + (planar_ ? 0 : u(rng)), v[2] + u(rng));
    dBodySetAngularVel(body, w[0] + (planar_ ? 0 : u(rng)), w[1] + u(rng), w[2] + (planar_ ? 0 : u(rng)));
  }
  for (int d = 0; d < dofs_; ++d) targets_[d] = std::clamp(ready_[d] + u(rng), lo_[d], hi_[d]);
  if (loco_.task == LocomotionTask::StandUp) setPose(*world_, 0, taskStart_);  // lying, then the noise's targets
  world_->setTargets(0, targets_);
  steps_ = 0;
  observe(observation);
}

StepResult LocomotionEnv::step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) {
  const double control = actionTargets(action, ready_, lo_, hi_, targets_);
  if (loco_.torqueActions) {
    for (int d = 0; d < dofs_; ++d) torques_[d] = unitAction(action[d]) * maxTorque_[d];
    world_->setTorques(0, torques_);
  } else
    world_->setTargets(0, targets_);
  const double x0 = world_->bonePosition(0, root_).x();
  if (!queuedPush_.isZero()) {
    dBodyAddForce(world_->odeBody(0, root_), queuedPush_.x(), queuedPush_.y(), queuedPush_.z());
    queuedPush_.setZero();
  }
  for (int s = 0; s < loco_.frameSkip; ++s) world_->step();
  const double x1 = world_->bonePosition(0, root_).x();
  ++steps_;
  observe(observation);
  StepResult r;
  const bool finite = observation.allFinite();
  const bool alive = finite && healthy();
  const double dt = loco_.frameSkip * world_->timestep();
  r.reward = loco_.forwardWeight * (x1 - x0) / dt + (alive ? loco_.aliveBonus : 0.0) - loco_.controlWeight * control;
  if (!finite) {
    observation.setZero();
    r.reward = 0;
  }
  r.terminated = !alive && (loco_.minHeight > -1e9 || loco_.maxHeight < 1e9 || loco_.maxPitch < 1e9 || !finite);
  if (loco_.task != LocomotionTask::Default && finite) {
    bool ended = false;
    r.reward = taskReward(observation, control, ended);
    r.terminated = ended;
  }
  r.truncated = !r.terminated && steps_ >= spec_.maxSteps;
  return r;
}

bool LocomotionEnv::snapshot(EnvSnapshot& out) const {
  world_->capture(out.world);
  out.steps = steps_;
  return true;
}

void LocomotionEnv::restore(const EnvSnapshot& snapshot) {
  world_->restore(snapshot.world);  // throws on another scene's state
  steps_ = static_cast<int>(snapshot.steps);
  queuedPush_.setZero();
}

void LocomotionEnv::resetToPose(const CharacterPose& pose, Eigen::Ref<Eigen::VectorXd> observation) {
  world_->restore(rest_);
  setPose(*world_, 0, pose);
  for (int d = 0; d < dofs_; ++d) targets_[d] = std::clamp(pose.angles[d], lo_[d], hi_[d]);
  world_->setTargets(0, targets_);
  queuedPush_.setZero();
  steps_ = 0;
  observe(observation);
}

CharacterPose LocomotionEnv::poseFromObservation(const Eigen::Ref<const Eigen::VectorXd>& o) const {
  if (o.size() != spec_.observations) throw std::invalid_argument("an observation of " + std::to_string(spec_.observations) + " entries expected");
  CharacterPose p = restPose_;
  int k = 0;
  p.rootPosition.z() = o[k++];
  if (planar_) {
    p.rootRotation = Eigen::AngleAxisd(o[k++], Eigen::Vector3d::UnitY()).toRotationMatrix() * restRotation_;
  } else {
    const Eigen::Quaterniond q(o[k], o[k + 1], o[k + 2], o[k + 3]);
    k += 4;
    p.rootRotation = q.normalized().toRotationMatrix() * restRotation_;
  }
  for (int d = 0; d < dofs_; ++d) p.angles[d] = o[k++];
  if (planar_) {
    p.rootVelocity = Eigen::Vector3d(o[k], 0, o[k + 1]);
    p.rootAngularVelocity = Eigen::Vector3d(0, o[k + 2], 0);
    k += 3;
  } else {
    p.rootVelocity = o.segment<3>(k);
    p.rootAngularVelocity = o.segment<3>(k + 3);
    k += 6;
  }
  for (int d = 0; d < dofs_; ++d) p.rates[d] = o[k++];
  return p;
}

std::vector<std::string> LocomotionEnv::observationNames() const {
  std::vector<std::string> names{"root_z"};
  if (planar_) names.push_back("root_pitch");
  else names.insert(names.end(), {"root_qw", "root_qx", "root_qy", "root_qz"});
  const auto dofs = world_->character(0).dofNames();
  names.insert(names.end(), dofs.begin(), dofs.end());
  if (planar_) names.insert(names.end(), {"root_vx", "root_vz", "root_wy"});
  else names.insert(names.end(), {"root_vx", "root_vy", "root_vz", "root_wx", "root_wy", "root_wz"});
  for (const auto& d : dofs) names.push_back(d + "_rate");
  return names;
}

bool LocomotionEnv::push(const Eigen::Vector3d& force) {
  if (!force.allFinite()) return false;
  queuedPush_ += force;
  return true;
}

std::vector<std::string> LocomotionEnv::stateNames() const {
  std::vector<std::string> names{"root_x", "root_y", "root_z", "pitch"};
  for (const auto& n : world_->character(0).dofNames()) names.push_back(n);
  return names;
}

std::vector<double> LocomotionEnv::state() const {
  const Eigen::Vector3d p = world_->bonePosition(0, root_);
  std::vector<double> s{p.x(), p.y(), p.z(), pitch()};
  std::vector<double> a(dofs_);
  world_->jointAngles(0, a, {});
  s.insert(s.end(), a.begin(), a.end());
  return s;
}

}  // namespace sparring
