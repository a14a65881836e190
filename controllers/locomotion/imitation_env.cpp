#include "controllers/locomotion/imitation_env.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace sparring {

double TerminationRule::threshold(long iteration) const {
  switch (kind) {
    case Kind::None: return -std::numeric_limits<double>::infinity();
    case Kind::Constant: return from;
    case Kind::Curriculum: {
      const double t = iterations > 0 ? std::clamp(static_cast<double>(iteration) / iterations, 0.0, 1.0) : 1.0;
      return from + (to - from) * t;
    }
  }
  return from;
}

std::string TerminationRule::name() const {
  if (kind == Kind::None) return "none";
  if (kind == Kind::Curriculum) {
    if (from == 0.75 && to == 0.5) return "curriculum";
    char buf[64];
    std::snprintf(buf, sizeof buf, "curriculum:%g:%g", from, to);
    return buf;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "constant:%g", from);
  return buf;
}

TerminationRule parseTermination(const std::string& text) {
  TerminationRule r;
  if (text == "curriculum") return r;
  const std::string ends = "curriculum:";
  if (text.rfind(ends, 0) == 0) {
    // curriculum:FROM:TO, both in (0, 1]
    const std::string rest = text.substr(ends.size());
    const size_t colon = rest.find(':');
    char *endFrom = nullptr, *endTo = nullptr;
    const std::string from = rest.substr(0, colon), to = colon == std::string::npos ? "" : rest.substr(colon + 1);
    r.from = std::strtod(from.c_str(), &endFrom);
    r.to = std::strtod(to.c_str(), &endTo);
    if (from.empty() || to.empty() || *endFrom || *endTo || !(r.from > 0 && r.from <= 1 && r.to > 0 && r.to <= 1))
      throw std::invalid_argument("termination '" + text + "': expected curriculum:FROM:TO with both thresholds in (0, 1]");
    return r;
  }
  if (text == "none") {
    r.kind = TerminationRule::Kind::None;
    return r;
  }
  const std::string prefix = "constant:";
  if (text.rfind(prefix, 0) == 0) {
    const std::string number = text.substr(prefix.size());
    char* end = nullptr;
    const double x = std::strtod(number.c_str(), &end);
    if (!number.empty() && end && *end == 0 && x > 0 && x <= 1) {
      r.kind = TerminationRule::Kind::Constant;
      r.from = r.to = x;
      return r;
    }
    throw std::invalid_argument("termination '" + text + "': the constant threshold must be a number in (0, 1]");
  }
  throw std::invalid_argument("unknown termination '" + text + "' (expected curriculum, curriculum:FROM:TO, none or constant:X)");
}

PushOptions parsePushes(const std::string& text) {
  PushOptions p;
  if (text == "off") return p;
  p.enabled = true;
  if (text == "on") return p;
  // FMIN:FMAX:IMIN:IMAX
  double v[4];
  size_t start = 0;
  int n = 0;
  for (; n < 4 && start <= text.size(); ++n) {
    const size_t colon = text.find(':', start);
    const std::string field = text.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    char* end = nullptr;
    v[n] = std::strtod(field.c_str(), &end);
    if (field.empty() || !end || *end != 0 || !std::isfinite(v[n])) break;
    start = colon == std::string::npos ? text.size() + 1 : colon + 1;
  }
  if (n != 4 || start != text.size() + 1)
    throw std::invalid_argument("pushes '" + text + "': expected off, on or FMIN:FMAX:IMIN:IMAX (newtons, steps)");
  if (v[0] < 0 || v[1] < v[0] || v[1] > 1e5)
    throw std::invalid_argument("pushes '" + text + "': the force range must satisfy 0 <= FMIN <= FMAX <= 100000 N");
  if (v[2] < 1 || v[3] < v[2] || v[3] > 1e6 || v[2] != std::floor(v[2]) || v[3] != std::floor(v[3]))
    throw std::invalid_argument("pushes '" + text + "': the interval must be whole steps with 1 <= IMIN <= IMAX");
  p.minForce = v[0], p.maxForce = v[1];
  p.minInterval = static_cast<int>(v[2]), p.maxInterval = static_cast<int>(v[3]);
  return p;
}

ImitationObservation parseImitationObservation(const std::string& text) {
  if (text == "released") return ImitationObservation::Released;
  if (text == "heading") return ImitationObservation::Heading;
  throw std::invalid_argument("unknown imitation observation '" + text + "' (expected released or heading)");
}

ImitationActions parseImitationActions(const std::string& text) {
  if (text == "absolute") return ImitationActions::Absolute;
  if (text == "residual") return ImitationActions::Residual;
  throw std::invalid_argument("unknown imitation actions '" + text + "' (expected absolute or residual)");
}

double ImitationTerms::reward() const {
  return 0.65 * std::exp(-26 * pose / bones) + 0.1 * std::exp(-1.3 * velocity / bones) +
         0.15 * std::exp(-160 * effectors / effectorCount) + 0.1 * std::exp(-10 * com);
}

ImitationTerms imitationTerms(const CycleFrame& now, const CycleFrame& ref, const Eigen::Vector3d& referenceCom) {
  ImitationTerms t;
  t.bones = static_cast<int>(ref.boneRotation.size());
  t.effectorCount = std::max<int>(1, static_cast<int>(ref.effectorPosition.size()));
  for (size_t b = 0; b < ref.boneRotation.size(); ++b) {
    t.pose += std::pow(now.boneRotation[b].angularDistance(ref.boneRotation[b]), 2);
    t.velocity += (now.boneAngularVelocity[b] - ref.boneAngularVelocity[b]).squaredNorm();
  }
  for (size_t e = 0; e < ref.effectorPosition.size(); ++e)
    t.effectors += (now.effectorPosition[e] - ref.effectorPosition[e]).squaredNorm();
  t.com = (now.com - referenceCom).squaredNorm();
  return t;
}

ImitationEnv::ImitationEnv(const SceneDef& scene, Cycle cycle, const std::string& cyclePath, ImitationOptions settings)
    : settings_(settings), cycle_(std::move(cycle)) {
  if (scene.characters.size() != 1) throw std::invalid_argument("imitate: the scene must hold exactly one character");
  world_ = std::make_unique<World>(scene);
  checkCycleFits(cycle_, *world_, 0, cyclePath);
  if (cycle_.frames.size() < 2) throw std::invalid_argument(cyclePath + ": a cycle needs at least 2 frames");
  if (std::abs(cycle_.rateHz * world_->timestep() - 1) > 1e-6)
    throw std::invalid_argument(cyclePath + ": recorded at " + std::to_string(cycle_.rateHz) + " Hz, but the scene steps at " +
                                std::to_string(1 / world_->timestep()) + " Hz");
  if (settings_.maxSeconds > 0) settings_.maxSteps = std::max(1, static_cast<int>(settings_.maxSeconds / world_->timestep() + 1e-9));
  if (settings_.maxSteps < 1) throw std::invalid_argument("imitate: max steps must be at least 1");
  if (settings_.maxStepsStart < 0 || (settings_.maxStepsStart > 0 && settings_.maxStepsIterations < 1))
    throw std::invalid_argument("imitate: an annealed time limit needs a start of at least 1 step and at least 1 iteration");
  if (!(settings_.residualScale > 0)) throw std::invalid_argument("imitate: the residual scale must be positive");
  task_ = std::make_unique<GaitTask>(*world_, 0, settings_.goal);
  framer_ = std::make_unique<CycleRecorder>(*world_, 0);
  for (const JointDef& j : world_->character(0).joints)
    for (const DofDef& d : j.dofs) lo_.push_back(d.lo), hi_.push_back(d.hi);
  targets_.assign(lo_.size(), 0.0);
  // The closing frame (a repeat of frame 0) is not stored: the stride is the COM's
  // advance over the n - 1 recorded steps, extended by one average step.
  const int n = static_cast<int>(cycle_.frames.size());
  stride_ = (cycle_.frames.back().com - cycle_.frames.front().com).head<2>() * n / (n - 1.0);
  taskSpeed_ = settings_.referenceSpeed ? referenceSpeed() : settings_.goal.speed;
  spec_.name = "imitate";
  // Heading: the released state less its spare slot, plus the root's velocity (3), the
  // walking direction (2) and the phase (2).
  spec_.observations = task_->stateSize() + (settings_.observation == ImitationObservation::Heading ? 6 : 0);
  spec_.actions = static_cast<int>(lo_.size());
  spec_.low = Eigen::VectorXd::Constant(spec_.actions, -1);
  spec_.high = Eigen::VectorXd::Constant(spec_.actions, 1);
  spec_.stepSeconds = world_->timestep();
  setTrainingIteration(0);
}

void ImitationEnv::setTrainingIteration(long iteration) {
  threshold_ = settings_.termination.threshold(iteration);
  spec_.maxSteps = settings_.maxSteps;
  if (settings_.maxStepsStart > 0) {
    const double t = std::clamp(static_cast<double>(iteration) / settings_.maxStepsIterations, 0.0, 1.0);
    spec_.maxSteps = static_cast<int>(std::lround(settings_.maxStepsStart + t * (settings_.maxSteps - settings_.maxStepsStart)));
  }
}

double ImitationEnv::referenceSpeed() const {
  const double seconds = cycle_.frames.size() / cycle_.rateHz;
  return stride_.norm() / seconds;
}

void ImitationEnv::setStartFrame(int frame) {
  if (frame < -1 || frame >= static_cast<int>(cycle_.frames.size()))
    throw std::invalid_argument("start frame " + std::to_string(frame) + " is outside the cycle (0.." +
                                std::to_string(cycle_.frames.size() - 1) + ")");
  startFrame_ = frame;
}

Eigen::Vector3d ImitationEnv::referenceCom() const {
  Eigen::Vector3d c = cycle_.frames[frame_].com;
  c.head<2>() += anchor_;
  return c;
}

void ImitationEnv::observe(Eigen::Ref<Eigen::VectorXd> o) const {
  const double phase = static_cast<double>(frame_) / cycle_.frames.size();
  if (settings_.observation == ImitationObservation::Released) {
    task_->state(*world_, std::span<double>(o.data(), o.size()));
    o[o.size() - 1] = phase;  // the spare slot
    return;
  }
  const CharacterDef& def = world_->character(0);
  const int root = def.rootBone;
  const Eigen::Matrix3d facing = world_->boneRotation(0, root) * def.bones[root].rotation.toRotationMatrix().transpose();
  const double heading = headingOf(facing);
  const Eigen::Quaterniond unturn(Eigen::AngleAxisd(-heading, Eigen::Vector3d::UnitZ()));
  long k = 0;
  o[k++] = world_->bonePosition(0, root).z();
  Eigen::Quaterniond q = unturn * Eigen::Quaterniond(world_->boneRotation(0, root));
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  o[k++] = q.w(), o[k++] = q.x(), o[k++] = q.y(), o[k++] = q.z();
  const Eigen::Vector3d v = unturn * world_->boneLinearVelocity(0, root);
  o[k++] = v.x(), o[k++] = v.y(), o[k++] = v.z();
  for (int b = 0; b < static_cast<int>(def.bones.size()); ++b) {
    const Eigen::Vector3d w = unturn * world_->boneAngularVelocity(0, b);
    o[k++] = w.x(), o[k++] = w.y(), o[k++] = w.z();
  }
  const int dofs = static_cast<int>(lo_.size());
  world_->jointAngles(0, std::span<double>(o.data() + k, dofs), {});
  k += dofs;
  const Eigen::Vector3d& goal = settings_.goal.direction;
  const double toGoal = std::atan2(goal.y(), goal.x()) - heading;
  o[k++] = std::cos(toGoal), o[k++] = std::sin(toGoal);
  o[k++] = std::cos(2 * std::numbers::pi * phase), o[k++] = std::sin(2 * std::numbers::pi * phase);
}

void ImitationEnv::reset(uint64_t seed, Eigen::Ref<Eigen::VectorXd> observation) {
  rng_.seed(seed);
  const int n = static_cast<int>(cycle_.frames.size());
  frame_ = startFrame_ >= 0 ? startFrame_ : std::uniform_int_distribution<int>(0, n - 1)(rng_);
  world_->restore(cycle_.frames[frame_].state);
  anchor_ = world_->centerOfMass(0).head<2>() - cycle_.frames[frame_].com.head<2>();
  steps_ = 0;
  fallen_ = false;
  terms_ = {};
  taskReward_ = 0;
  queuedPush_.setZero();
  lastPush_ = -1000000;
  nextPush_ = settings_.pushes.enabled
                  ? std::uniform_int_distribution<int>(settings_.pushes.minInterval, settings_.pushes.maxInterval)(rng_)
                  : -1;
  observe(observation);
}

void ImitationEnv::advanceReference() {
  const int n = static_cast<int>(cycle_.frames.size());
  if (frame_ + 1 < n) {
    ++frame_;
    return;
  }
  // Wrap: the next target is frame 0 one stride on from where the character is now,
  // as if the reference's last frame stood at the character.
  anchor_ = world_->centerOfMass(0).head<2>() + stride_ - cycle_.frames.back().com.head<2>();
  frame_ = 0;
}

bool ImitationEnv::push(const Eigen::Vector3d& force) {
  if (!force.allFinite()) return false;
  queuedPush_ += force;
  return true;
}

void ImitationEnv::randomPush() {
  const PushOptions& p = settings_.pushes;
  std::uniform_real_distribution<double> force(p.minForce, p.maxForce), sign(-1, 1);
  const int bones = static_cast<int>(world_->character(0).bones.size());
  const int bone = std::uniform_int_distribution<int>(0, bones - 1)(rng_);
  auto signed_ = [&] { return (sign(rng_) < 0 ? -1 : 1) * force(rng_); };
  const double fx = signed_(), fy = signed_(), fz = force(rng_) / 5;
  dBodyAddForce(world_->odeBody(0, bone), fx, fy, fz);
  nextPush_ = steps_ + std::uniform_int_distribution<int>(p.minInterval, p.maxInterval)(rng_);
  lastPush_ = steps_;
}

StepResult ImitationEnv::step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) {
  advanceReference();
  // The reference's control into the frame it now shows (its world state holds the
  // targets that stepped into it).
  const std::vector<double>& feedForward = cycle_.frames[frame_].state.targets;
  for (size_t d = 0; d < targets_.size(); ++d) {
    const double a = std::isfinite(action[d]) ? std::clamp(action[d], -1.0, 1.0) : 0.0;
    if (settings_.actions == ImitationActions::Residual)
      targets_[d] = std::clamp(feedForward[d] + a * settings_.residualScale * (hi_[d] - lo_[d]) / 2, lo_[d], hi_[d]);
    else
      targets_[d] = lo_[d] + (a + 1) / 2 * (hi_[d] - lo_[d]);
  }
  world_->setTargets(0, targets_);
  if (nextPush_ >= 0 && steps_ >= nextPush_) randomPush();
  if (!queuedPush_.isZero()) {
    dBodyAddForce(world_->odeBody(0, world_->character(0).rootBone), queuedPush_.x(), queuedPush_.y(), queuedPush_.z());
    queuedPush_.setZero();
  }
  const Eigen::Vector3d comBefore = world_->centerOfMass(0);
  world_->step();
  ++steps_;
  observe(observation);
  StepResult r;
  fallen_ = task_->fallen(*world_);
  if (fallen_ || task_->broken(comBefore, *world_) || !observation.allFinite()) {
    if (!observation.allFinite()) observation.setZero();
    terms_ = {};
    taskReward_ = 0;
    r.reward = 0;
    r.terminated = true;
    return r;
  }
  const CycleFrame now = framer_->frame(*world_);
  terms_ = imitationTerms(now, cycle_.frames[frame_], referenceCom());
  const Eigen::Vector3d v = world_->centerOfMassVelocity(0);
  const Eigen::Vector2d dv = v.head<2>() - taskSpeed_ * settings_.goal.direction.head<2>().normalized();
  taskReward_ = std::exp(-2.5 * dv.squaredNorm());
  r.reward = settings_.taskWeight * taskReward_ + settings_.imitationWeight * terms_.reward();
  const bool grace = steps_ - lastPush_ <= settings_.pushes.graceSteps;
  r.terminated = r.lowReward = r.reward < threshold_ && !grace;
  r.truncated = !r.terminated && steps_ >= spec_.maxSteps;
  return r;
}

std::vector<std::string> ImitationEnv::stateNames() const {
  std::vector<std::string> names{"time_s", "speed_mps", "fallen", "frame", "com_x", "com_y", "com_z"};
  for (const auto& n : world_->character(0).dofNames()) names.push_back(n);
  return names;
}

std::vector<double> ImitationEnv::state() const {
  const Eigen::Vector3d com = world_->centerOfMass(0);
  std::vector<double> s{steps_ * world_->timestep(), task_->forwardSpeed(*world_), fallen_ ? 1.0 : 0.0, static_cast<double>(frame_),
                        com.x(), com.y(), com.z()};
  std::vector<double> a(lo_.size());
  world_->jointAngles(0, a, {});
  s.insert(s.end(), a.begin(), a.end());
  return s;
}

}  // namespace sparring
