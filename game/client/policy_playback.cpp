#include "game/client/policy_playback.h"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "controllers/envs/env_registry.h"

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
  return j.is_object() && j.contains("format") && (j["format"] == "sparring-policy" || j["format"] == "sparring-hlc-result");
}

namespace {
bool isResultFile(const std::string& path) {
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains("format") && j["format"] == "sparring-hlc-result";
}
}  // namespace

void PolicyPlayback::loadResult(const std::string& path, EnvOptions& options) {
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  auto field = [&](const char* name) -> const nlohmann::json& {
    if (!j.contains(name)) throw std::invalid_argument(path + ": field '" + std::string(name) + "' is missing");
    return j[name];
  };
  try {
    if (field("version").get<int>() != 1) throw std::invalid_argument(path + ": version " + field("version").dump() + " (this build reads 1)");
    envName_ = field("env").get<std::string>();
    const std::string task = field("task").get<std::string>();
    options.task = task == "default" ? "" : task;
    options.llc = field("llc").get<std::string>();
    options.actionRepeat = field("action_repeat").get<int>();
    if (j.contains("actions")) options.actions = j["actions"].get<std::string>();
    startSeed_ = field("start_seed").get<uint64_t>();
    recordedReturn_ = field("return").get<double>();
    for (const auto& a : field("trajectory")) {
      const auto values = a.get<std::vector<double>>();
      recorded_.emplace_back(Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<long>(values.size())));
    }
    label_ = field("method").get<std::string>() + " " + task + (options.llc.empty() ? (options.actions == "torque" ? ", raw torques" : ", raw actions") : ", via LLC");
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(path + ": not a readable hlc result (" + e.what() + ")");
  }
  if (recorded_.empty()) throw std::invalid_argument(path + ": the result's trajectory is empty");
}

PolicyPlayback::PolicyPlayback(const std::string& path, const std::string& assets, uint64_t seed) : seed_(seed) {
  EnvOptions options;
  if (isResultFile(path)) {
    loadResult(path, options);
  } else {
    policy_ = loadPolicy(path);
    envName_ = policy_.env;
    options = policy_.envOptions;
    options.evaluation = true;  // no curriculum, no early end on a low reward
  }
  options.maxSteps = kEndlessSteps;
  env_ = makeEnv(envName_, assets, options);
  const EnvSpec& spec = env_->spec();
  if (!env_->world())
    throw std::invalid_argument(path + ": env '" + envName_ + "' has no physical world to show");
  if (replay()) {
    for (const auto& a : recorded_)
      if (a.size() != spec.actions)
        throw std::invalid_argument(path + ": a recorded action has " + std::to_string(a.size()) + " entries; env '" + spec.name + "' takes " +
                                    std::to_string(spec.actions));
  } else if (policy_.policy.observations() != spec.observations || policy_.policy.actions() != spec.actions) {
    throw std::invalid_argument(path + " does not fit env '" + envName_ + "' (observation or action size)");
  }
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
  env_->reset(replay() ? startSeed_ : mixSeed(seed_, 0), obs_);
  current_ = previous_ = w.capture();
}

void PolicyPlayback::restart() {
  ++episode_;
  env_->reset(replay() ? startSeed_ : mixSeed(seed_, static_cast<uint64_t>(episode_)), obs_);  // a replay: its own start again
  steps_ = 0, distance_ = 0, speed_mps_ = 0, fallenFor_ = -1, return_ = 0;
  ended_ = false;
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
  if (replay()) {
    mean_ = recorded_[static_cast<size_t>(steps_)];
  } else {
    if (policy_.normalized)
      policy_.normalizer.normalize(obs_, x_);
    else
      x_ = obs_;
    policy_.policy.infer(x_, mean_, logStd_);
  }
  const double before = comX();
  const StepResult r = env_->step(mean_, obs_);
  ++steps_;
  return_ += r.reward;
  const double dx = comX() - before;
  distance_ += dx;
  speed_mps_ = dx / stepSeconds_;
  trace_.push_back(static_cast<float>(speed_mps_));
  if (trace_.size() > traceLength_) trace_.erase(trace_.begin());
  current_ = env_->world()->capture();
  if (r.terminated) {
    ++falls_;
    fallenFor_ = 0;
  } else if (replay() && steps_ == static_cast<long>(recorded_.size())) {
    fallenFor_ = 0, ended_ = true;  // the recorded episode is over: hold its last pose for a moment, then start over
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
