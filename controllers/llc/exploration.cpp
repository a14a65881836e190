#include "controllers/llc/exploration.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "controllers/learning/locomotion_env.h"
#include "controllers/learning/vector_env.h"
#include "engine/asset_error.h"
#include "engine/json_fields.h"

namespace sparring {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr const char* kMagic = "sparring-exploration 1";

// A uniformly random rotation from three uniforms (Shoemake), from our own generator.
Eigen::Quaterniond randomRotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  const double u1 = u(rng), u2 = u(rng), u3 = u(rng);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2),
                            b * std::sin(2 * kPi * u3));
}

double clippedNormal(std::mt19937_64& rng, double sd) {
  if (sd <= 0) return 0;
  std::normal_distribution<double> n(0, sd);
  return std::clamp(n(rng), -2 * sd, 2 * sd);
}

Eigen::VectorXd randomAction(const EnvSpec& spec, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::VectorXd a(spec.actions);
  for (int d = 0; d < spec.actions; ++d) a[d] = spec.low[d] + (spec.high[d] - spec.low[d]) * u(rng);
  return a;
}

// The joint ranges a character reaches in the air under random actions.
void discoverRanges(LocomotionEnv& env, uint64_t seed, Eigen::VectorXd& low, Eigen::VectorXd& high) {
  std::mt19937_64 rng(mixSeed(seed, 0x7A));
  CharacterPose lifted = env.restPose();
  lifted.rootPosition.z() += 1.0;
  Eigen::VectorXd obs(env.spec().observations);
  env.resetToPose(lifted, obs);
  const int dofs = static_cast<int>(lifted.angles.size());
  low = Eigen::Map<const Eigen::VectorXd>(lifted.angles.data(), dofs);
  high = low;
  for (int step = 0; step < 500; ++step) {
    env.step(randomAction(env.spec(), rng), obs);
    CharacterPose now = currentPose(*env.world(), 0);
    for (int d = 0; d < dofs; ++d) low[d] = std::min(low[d], now.angles[d]), high[d] = std::max(high[d], now.angles[d]);
    if (env.touchesGround()) {  // back into the air, the joints as they are
      now.rootPosition = lifted.rootPosition;
      env.resetToPose(now, obs);
    }
  }
}

void writeRaw(std::ostream& out, const double* v, long n) {
  static_assert(std::endian::native == std::endian::little, "the exploration format is little-endian");
  out.write(reinterpret_cast<const char*>(v), n * static_cast<long>(sizeof(double)));
}

}  // namespace

CharacterPose contactStart(LocomotionEnv& env, const Eigen::VectorXd& jointLow, const Eigen::VectorXd& jointHigh,
                           std::mt19937_64& rng) {
  Eigen::VectorXd obs(env.spec().observations);
  std::uniform_real_distribution<double> u(0, 1);
  const CharacterPose& rest = env.restPose();
  CharacterPose p = rest;
  const double sr = u(rng), sv = u(rng);
  if (env.planar()) {
    const double turn = (2 * u(rng) - 1) * kPi * sr;
    p.rootRotation = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitY()).toRotationMatrix() * rest.rootRotation;
    p.rootVelocity = Eigen::Vector3d(clippedNormal(rng, 4 * sv), 0, clippedNormal(rng, 4 * sv));
    p.rootAngularVelocity = Eigen::Vector3d(0, clippedNormal(rng, 0.5 * kPi * sv), 0);
  } else {
    const Eigen::Quaterniond turn = Eigen::Quaterniond::Identity().slerp(sr, randomRotation(rng));
    p.rootRotation = turn.toRotationMatrix() * rest.rootRotation;
    for (int i = 0; i < 3; ++i) p.rootVelocity[i] = clippedNormal(rng, 4 * sv);
    for (int i = 0; i < 3; ++i) p.rootAngularVelocity[i] = clippedNormal(rng, 0.5 * kPi * sv);
  }
  for (size_t d = 0; d < p.angles.size(); ++d) {
    const double uniform = jointLow[d] + (jointHigh[d] - jointLow[d]) * u(rng);
    p.angles[d] = rest.angles[d] + sr * (uniform - rest.angles[d]);
    p.rates[d] = clippedNormal(rng, kPi * sv);
  }
  // Down from 2 m above the rest height in 1 cm steps to the first contact.
  const double top = rest.rootPosition.z() + 2.0;
  double height = top;
  for (int k = 0; k <= 400; ++k) {
    p.rootPosition.z() = top - 0.01 * k;
    env.resetToPose(p, obs);
    if (env.touchesGround()) break;
    height = p.rootPosition.z();
  }
  const double pick = u(rng), raise = u(rng);
  p.rootPosition.z() = height + (pick < 0.1 ? raise : pick < 0.5 ? 0.05 * raise : 0.0);
  env.resetToPose(p, obs);
  return p;
}

ExplorationData explore(const std::string& envName, const MakeLocomotionEnv& make, const ExplorationOptions& o,
                        const std::function<void(long, long)>& progress, Communicator& comm) {
  if (o.method != "contact" && o.method != "naive")
    throw std::invalid_argument("unknown exploration method '" + o.method + "' (contact or naive)");
  const bool contact = o.method == "contact";
  const int perEpisode = o.stepsPerEpisode > 0 ? o.stepsPerEpisode : contact ? 5 : 100;
  if (o.tuples < 1) throw std::invalid_argument("exploration needs at least one tuple");
  // One env per worker, alive until every worker is done (they share the spec).
  std::vector<std::unique_ptr<LocomotionEnv>> envs;
  envs.push_back(make());
  LocomotionEnv* first = envs[0].get();
  const EnvSpec spec = first->spec();
  ExplorationData data;
  data.env = envName;
  data.method = o.method;
  data.seed = o.seed;
  data.stepsPerEpisode = perEpisode;
  data.actionRepeat = o.actionRepeat;
  data.stepSeconds = spec.stepSeconds;
  data.observationNames = first->observationNames();
  const int dofs = static_cast<int>(first->restPose().angles.size());
  data.jointLow = Eigen::VectorXd::Zero(dofs), data.jointHigh = Eigen::VectorXd::Zero(dofs);
  if (contact) discoverRanges(*first, o.seed, data.jointLow, data.jointHigh);
  const long n = o.tuples, episodes = (n + perEpisode - 1) / perEpisode;
  // Zeros where another rank's episodes go: the sum over ranks assembles the data.
  data.observations = Eigen::MatrixXd::Zero(spec.observations, n);
  data.next = Eigen::MatrixXd::Zero(spec.observations, n);
  data.actions = Eigen::MatrixXd::Zero(spec.actions, n);
  data.parent.assign(n, 0);
  const long ranks = comm.size(), rank = comm.rank();
  const long mine = (episodes - rank + ranks - 1) / ranks, myTuples = std::min(n, mine * perEpisode);
  std::atomic<long> nextEpisode{0}, done{0};
  auto worker = [&](LocomotionEnv* env) {
    Eigen::VectorXd obs(spec.observations), after(spec.observations);
    for (long e; (e = rank + ranks * nextEpisode++) < episodes;) {
      std::mt19937_64 rng(mixSeed(o.seed, 0xE9, e));
      if (contact) {
        contactStart(*env, data.jointLow, data.jointHigh, rng);
        env->observe(obs);
      } else {
        env->reset(mixSeed(o.seed, 0xEA, e), obs);
      }
      for (int t = 0; t < perEpisode; ++t) {
        const long k = e * perEpisode + t;
        if (k >= n) break;
        const Eigen::VectorXd a = randomAction(spec, rng);
        env->step(a, after);  // a fall does not end the episode: the tuples stay evenly laid out
        data.observations.col(k) = obs;
        data.actions.col(k) = a;
        data.next.col(k) = after;
        data.parent[k] = t == 0 ? -1 : k - 1;
        obs = after;
        ++done;
      }
    }
  };
  for (int t = 1; t < std::max(1, o.threads); ++t) envs.push_back(make());
  std::vector<std::thread> pool;
  for (size_t t = 1; t < envs.size(); ++t) pool.emplace_back(worker, envs[t].get());
  std::thread own(worker, first);
  while (done < myTuples && progress) {
    progress(done * ranks, n);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  own.join();
  for (auto& t : pool) t.join();
  if (ranks > 1) {
    comm.sum(data.observations.data(), data.observations.size());
    comm.sum(data.next.data(), data.next.size());
    comm.sum(data.actions.data(), data.actions.size());
    std::vector<double> parents(data.parent.begin(), data.parent.end());
    comm.sum(parents.data(), n);
    for (long k = 0; k < n; ++k) data.parent[k] = static_cast<int64_t>(parents[k]);
  }
  if (progress) progress(n, n);
  return data;
}

void saveExploration(const ExplorationData& d, const std::string& path) {
  nlohmann::json header = {{"format", "sparring-exploration"},
                           {"version", 1},
                           {"env", d.env},
                           {"method", d.method},
                           {"action_repeat", d.actionRepeat},
                           {"step_seconds", d.stepSeconds},
                           {"seed", d.seed},
                           {"steps_per_episode", d.stepsPerEpisode},
                           {"tuples", d.size()},
                           {"observations", d.observations.rows()},
                           {"actions", d.actions.rows()},
                           {"observation_names", d.observationNames},
                           {"joint_low", std::vector<double>(d.jointLow.data(), d.jointLow.data() + d.jointLow.size())},
                           {"joint_high", std::vector<double>(d.jointHigh.data(), d.jointHigh.data() + d.jointHigh.size())}};
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + path);
    out << kMagic << "\n" << header.dump() << "\n";
    for (long k = 0; k < d.size(); ++k) {
      writeRaw(out, d.observations.col(k).data(), d.observations.rows());
      writeRaw(out, d.actions.col(k).data(), d.actions.rows());
      writeRaw(out, d.next.col(k).data(), d.next.rows());
      out.write(reinterpret_cast<const char*>(&d.parent[k]), sizeof(int64_t));
    }
    if (!out.flush()) throw std::runtime_error("cannot write " + path + " (disk full?)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot write " + path);
}

ExplorationData loadExploration(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw AssetError(path, "", "cannot open the exploration file");
  std::string magic, headerLine;
  std::getline(in, magic);
  if (magic.rfind("sparring-exploration ", 0) != 0)
    throw AssetError(path, "", "not an exploration file (sparring-lab explore writes them)");
  if (magic != kMagic) throw AssetError(path, "", "exploration format '" + magic + "': this build reads '" + kMagic + "'");
  if (!std::getline(in, headerLine)) throw AssetError(path, "", "truncated: no header");
  const nlohmann::json doc = JsonField::parseDocument(headerLine, path);
  const JsonField h(doc, path, "");
  h.requireFormat("sparring-exploration");
  ExplorationData d;
  d.env = h["env"].string();
  d.method = h["method"].string();
  d.actionRepeat = h["action_repeat"].integer();
  d.stepSeconds = h["step_seconds"].positiveNumber();
  d.seed = h["seed"].raw().get<uint64_t>();
  d.stepsPerEpisode = h["steps_per_episode"].integer();
  const long n = h["tuples"].raw().get<long>();
  const int obs = h["observations"].integer(), act = h["actions"].integer();
  if (n < 1 || obs < 1 || act < 1) h["tuples"].fail("the sizes must be positive");
  for (const JsonField& name : h["observation_names"].elements()) d.observationNames.push_back(name.string());
  if (static_cast<int>(d.observationNames.size()) != obs) h["observation_names"].fail("must name every observation entry");
  const std::vector<double> lo = h["joint_low"].numbers(), hi = h["joint_high"].numbers();
  d.jointLow = Eigen::Map<const Eigen::VectorXd>(lo.data(), lo.size());
  d.jointHigh = Eigen::Map<const Eigen::VectorXd>(hi.data(), hi.size());
  const long record = (2L * obs + act + 1) * 8, start = static_cast<long>(in.tellg());
  in.seekg(0, std::ios::end);
  const long bytes = static_cast<long>(in.tellg()) - start;
  if (bytes != n * record) {
    std::ostringstream why;
    if (bytes < n * record) why << "truncated: it holds " << bytes / record << " of its " << n << " tuples";
    else why << bytes - n * record << " bytes past its " << n << " tuples";
    throw AssetError(path, "", why.str());
  }
  in.seekg(start);
  d.observations.resize(obs, n), d.actions.resize(act, n), d.next.resize(obs, n);
  d.parent.resize(n);
  for (long k = 0; k < n; ++k) {
    in.read(reinterpret_cast<char*>(d.observations.col(k).data()), obs * 8L);
    in.read(reinterpret_cast<char*>(d.actions.col(k).data()), act * 8L);
    in.read(reinterpret_cast<char*>(d.next.col(k).data()), obs * 8L);
    in.read(reinterpret_cast<char*>(&d.parent[k]), 8);
    if (d.parent[k] < -1 || d.parent[k] >= k)
      throw AssetError(path, "tuple " + std::to_string(k), "parent " + std::to_string(d.parent[k]) + " is not an earlier tuple");
  }
  if (!in) throw AssetError(path, "", "read error");
  return d;
}

}  // namespace sparring
