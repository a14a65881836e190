#include "game/client/policy_playback.h"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace sparring::client {

namespace {
constexpr double kTraceSeconds = 10;
constexpr double kLieSeconds = 1;        // how long a fallen character stays down before the next episode
constexpr int kEndlessSteps = 1 << 30;   // no time limit in the viewer
}  // namespace

bool isPolicyFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return false;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains("format") && j["format"] == "sparring-policy";
}

PolicyPlayback::PolicyPlayback(const std::string& policyPath, const std::string& assets, uint64_t seed)
    : policy_(loadPolicy(policyPath)), seed_(seed) {
  envName_ = policy_.env;
  EnvOptions options = policy_.envOptions;
  options.evaluation = true;  // no curriculum, no early end on a low reward
  options.maxSteps = kEndlessSteps;
  env_ = makeEnv(envName_, assets, options);
  const EnvSpec& spec = env_->spec();
  if (!env_->world())
    throw std::invalid_argument(policyPath + ": env '" + envName_ + "' has no physical world to show");
  if (policy_.policy.observations() != spec.observations || policy_.policy.actions() != spec.actions)
    throw std::invalid_argument(policyPath + " does not fit env '" + envName_ + "' (observation or action size)");
  stepSeconds_ = spec.stepSeconds;
  const World& w = *env_->world();
  for (int b = 0; b < static_cast<int>(w.character(0).bones.size()); ++b) {
    dMass m;
    dBodyGetMass(w.odeBody(0, b), &m);
    mass_ += m.mass;
  }
  traceLength_ = static_cast<size_t>(std::lround(kTraceSeconds / stepSeconds_));
  obs_.resize(spec.observations), x_.resize(spec.observations);
  mean_.resize(spec.actions), logStd_.resize(spec.actions);
  env_->reset(mixSeed(seed_, 0), obs_);
  current_ = previous_ = w.capture();
}

void PolicyPlayback::restart() {
  ++episode_;
  env_->reset(mixSeed(seed_, static_cast<uint64_t>(episode_)), obs_);
  steps_ = 0, distance_ = 0, speed_mps_ = 0, fallenFor_ = -1;
  trace_.clear();
  current_ = previous_ = env_->world()->capture();
}

double PolicyPlayback::comX() const { return env_->world()->centerOfMass(0).x(); }

void PolicyPlayback::push(const Eigen::Vector3d& deltaVelocity) {
  if (fallen()) return;
  if (env_->push(deltaVelocity * mass_ / env_->world()->timestep())) ++pushes_;
}

void PolicyPlayback::step() {
  previous_ = current_;
  if (fallen()) {  // lying down: time passes, the world does not
    fallenFor_ += stepSeconds_;
    if (fallenFor_ >= kLieSeconds) restart();
    return;
  }
  if (policy_.normalized)
    policy_.normalizer.normalize(obs_, x_);
  else
    x_ = obs_;
  policy_.policy.infer(x_, mean_, logStd_);
  const double before = comX();
  const StepResult r = env_->step(mean_, obs_);
  ++steps_;
  const double dx = comX() - before;
  distance_ += dx;
  speed_mps_ = dx / stepSeconds_;
  trace_.push_back(static_cast<float>(speed_mps_));
  if (trace_.size() > traceLength_) trace_.erase(trace_.begin());
  current_ = env_->world()->capture();
  if (r.terminated) {
    ++falls_;
    fallenFor_ = 0;
  } else if (r.truncated) {
    restart();
  }
}

void PolicyPlayback::advance(double seconds) {
  if (paused_) return;
  time_ += std::max(0.0, seconds) * speed_;
  // A slow display must not make the simulation fall behind for ever: at most a
  // quarter second of steps per call.
  const int most = std::max(1, static_cast<int>(0.25 / stepSeconds_));
  for (int n = 0; time_ >= stepSeconds_ && n < most; ++n) {
    time_ -= stepSeconds_;
    step();
  }
  time_ = std::min(time_, stepSeconds_);
  alpha_ = std::clamp(time_ / stepSeconds_, 0.0, 1.0);
}

Eigen::Vector3d PolicyPlayback::rootPosition() const {
  const int root = scene().characters[0].def.rootBone;
  const auto& a = previous_.bodies[root].position;
  const auto& b = current_.bodies[root].position;
  return Eigen::Vector3d(a[0] + (b[0] - a[0]) * alpha_, a[1] + (b[1] - a[1]) * alpha_, a[2] + (b[2] - a[2]) * alpha_);
}

}  // namespace sparring::client
