// The native half of the `sparring` Python package (`sparring._sparring`): every lab
// env by name, a batch of envs stepped together in C++ on worker threads (with the
// GIL released), and policy files. The Gymnasium classes around it are Python
// (python/sparring/__init__.py); this file only converts and checks.
//
// Episode seeds: reset(seed) starts an episode with that seed; an episode started
// without one (Gymnasium's autoreset, reset() with no seed) gets mix_seed(base, k) for
// its k-th such reset after the last seeded one, in the single env and in each slot of
// the batch alike, so slot i of a batch seeded with s + i replays a single env seeded
// with s + i bit for bit.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <stdexcept>
#include <type_traits>
#include <string>
#include <vector>

#include "controllers/envs/env_registry.h"
#include "controllers/learning/env.h"
#include "controllers/learning/policy_file.h"
#include "controllers/rollout_pool.h"
#include "engine/asset_error.h"
#include "engine/scene_def.h"

namespace py = pybind11;
using namespace sparring;

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

template <class T>
T option(const std::string& key, const py::handle& value, const char* type) {
  // A bool is an int to Python: refuse it where a number is meant.
  if constexpr (!std::is_same_v<T, bool> && !std::is_same_v<T, std::string>)
    if (py::isinstance<py::bool_>(value)) throw py::type_error("env option '" + key + "' must be " + type + ", not bool");
  try {
    return value.cast<T>();
  } catch (const py::cast_error&) {
    throw py::type_error("env option '" + key + "' must be " + type + ", not " +
                         std::string(py::str(value.get_type().attr("__name__"))));
  }
}

EnvOptions optionsFrom(const py::dict& d) {
  EnvOptions o;
  for (const auto& [k, v] : d) {
    const std::string key = py::str(k);
    if (key == "task") o.task = option<std::string>(key, v, "str");
    else if (key == "actions") o.actions = option<std::string>(key, v, "str");
    else if (key == "character") o.character = option<std::string>(key, v, "str");
    else if (key == "reference") o.reference = option<std::string>(key, v, "str");
    else if (key == "termination") o.termination = option<std::string>(key, v, "str");
    else if (key == "termination_iterations") o.terminationIterations = option<long>(key, v, "int");
    else if (key == "evaluation") o.evaluation = option<bool>(key, v, "bool");
    else if (key == "start_frame") o.startFrame = option<int>(key, v, "int");
    else if (key == "max_steps") o.maxSteps = option<int>(key, v, "int");
    else if (key == "pushes") o.pushes = option<std::string>(key, v, "str");
    else if (key == "action_repeat") o.actionRepeat = option<int>(key, v, "int");
    else if (key == "llc") o.llc = option<std::string>(key, v, "str");
    else
      throw std::invalid_argument("unknown env option '" + key +
                                  "' (known: task, actions, character, reference, termination, termination_iterations, "
                                  "evaluation, start_frame, max_steps, pushes, action_repeat, llc)");
  }
  if (o.maxSteps < 0) throw std::invalid_argument("max_steps must not be negative");
  return o;
}

// New arrays always get explicit strides: Debian 12's pybind11 (2.10) computes default
// strides from the dtype's item size at an offset that numpy 2 moved, and gets 0.
template <class T>
py::array_t<T> newArray(py::ssize_t n, const T* data = nullptr) {
  return py::array_t<T>(std::vector<py::ssize_t>{n}, std::vector<py::ssize_t>{sizeof(T)}, data);
}
py::array_t<double> newMatrix(py::ssize_t rows, py::ssize_t cols) {
  return py::array_t<double>(std::vector<py::ssize_t>{rows, cols},
                             std::vector<py::ssize_t>{cols * py::ssize_t(sizeof(double)), sizeof(double)});
}

py::array_t<double> toArray(const Eigen::Ref<const Eigen::VectorXd>& v) { return newArray<double>(v.size(), v.data()); }

std::string shapeText(const Array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// One episode-seed rule for the single env and every batch slot.
struct EpisodeSeeds {
  uint64_t base = 0, k = 0;
  uint64_t seeded(uint64_t seed) { base = seed, k = 0; return seed; }
  uint64_t next() { return mixSeed(base, ++k); }
};

class PyEnv {
 public:
  PyEnv(const std::string& name, const std::string& assets, const py::dict& options)
      : env_(makeEnv(name, assets, optionsFrom(options))), obs_(env_->spec().observations) {}

  const EnvSpec& spec() const { return env_->spec(); }

  py::array_t<double> reset(std::optional<uint64_t> seed) {
    if (!seed && !started_) throw std::invalid_argument("the first reset needs a seed");
    env_->reset(seed ? seeds_.seeded(*seed) : seeds_.next(), obs_);
    started_ = true, ended_ = false;
    return toArray(obs_);
  }

  py::tuple step(const Array& action) {
    if (!started_) throw std::runtime_error("step() before reset(): reset the env first");
    if (ended_) throw std::runtime_error("the episode has ended (terminated or truncated): reset the env first");
    const int n = spec().actions;
    if (action.ndim() != 1 || action.shape(0) != n)
      throw std::invalid_argument("action of shape " + shapeText(action) + ", the env takes (" + std::to_string(n) + ",)");
    const Eigen::Map<const Eigen::VectorXd> a(action.data(), n);
    StepResult r;
    {
      py::gil_scoped_release release;
      r = env_->step(a, obs_);
    }
    ended_ = r.done();
    return py::make_tuple(toArray(obs_), r.reward, r.terminated, r.truncated);
  }

  std::vector<std::string> stateNames() const { return env_->stateNames(); }
  std::vector<double> state() const { return env_->state(); }
  // The simulated world, for sparring._render (a capsule: the modules share no types).
  bool hasWorld() const { return env_->world() != nullptr; }
  py::capsule world() const {
    if (!env_->world()) throw std::invalid_argument("env '" + spec().name + "' has no physical world to draw");
    return py::capsule(static_cast<const void*>(env_->world()), "sparring.World");
  }

 private:
  std::unique_ptr<Env> env_;
  Eigen::VectorXd obs_;
  EpisodeSeeds seeds_;
  bool started_ = false, ended_ = false;
};

// N envs stepped together; Gymnasium's "next step" autoreset: a slot whose episode
// ended is reset by the following step() (reward 0, neither terminated nor truncated).
class PyBatchEnv {
 public:
  PyBatchEnv(const std::string& name, const std::string& assets, const py::dict& options, int count, int threads) {
    if (count < 1 || count > 4096) throw std::invalid_argument("num_envs must be in 1..4096, not " + std::to_string(count));
    if (threads < 1 || threads > 256) throw std::invalid_argument("threads must be in 1..256, not " + std::to_string(threads));
    const EnvOptions o = optionsFrom(options);
    for (int i = 0; i < count; ++i) envs_.push_back(makeEnv(name, assets, o));
    const EnvSpec& s = envs_[0]->spec();
    obs_.resize(s.observations, count);
    seeds_.resize(count);
    results_.resize(count);
    ended_.assign(count, false);
    pool_ = std::make_unique<RolloutPool>(threads);
  }

  const EnvSpec& spec() const { return envs_[0]->spec(); }
  int count() const { return static_cast<int>(envs_.size()); }

  py::array_t<double> reset(const std::vector<uint64_t>& seeds) {
    if (static_cast<int>(seeds.size()) != count())
      throw std::invalid_argument(std::to_string(seeds.size()) + " seeds for " + std::to_string(count()) + " envs");
    {
      py::gil_scoped_release release;
      pool_->run(count(), [&](int i, int) { envs_[i]->reset(seeds_[i].seeded(seeds[i]), obs_.col(i)); });
    }
    ended_.assign(count(), false);
    started_ = true;
    return observations();
  }

  py::tuple step(const Array& actions) {
    if (!started_) throw std::runtime_error("step() before reset(): reset the envs first");
    const int n = spec().actions;
    if (actions.ndim() != 2 || actions.shape(0) != count() || actions.shape(1) != n)
      throw std::invalid_argument("actions of shape " + shapeText(actions) + ", the envs take (" + std::to_string(count()) +
                                  ", " + std::to_string(n) + ")");
    const double* data = actions.data();
    {
      py::gil_scoped_release release;
      pool_->run(count(), [&](int i, int) {
        if (ended_[i]) {
          envs_[i]->reset(seeds_[i].next(), obs_.col(i));
          results_[i] = {};
          ended_[i] = false;
          return;
        }
        const Eigen::Map<const Eigen::VectorXd> a(data + static_cast<size_t>(i) * n, n);
        results_[i] = envs_[i]->step(a, obs_.col(i));
        ended_[i] = results_[i].done();
      });
    }
    py::array_t<double> rewards = newArray<double>(count());
    py::array_t<bool> terminated = newArray<bool>(count()), truncated = newArray<bool>(count());
    for (int i = 0; i < count(); ++i) {
      rewards.mutable_data()[i] = results_[i].reward;
      terminated.mutable_data()[i] = results_[i].terminated;
      truncated.mutable_data()[i] = results_[i].truncated;
    }
    return py::make_tuple(observations(), rewards, terminated, truncated);
  }

 private:
  py::array_t<double> observations() const {
    const int m = spec().observations;
    py::array_t<double> a = newMatrix(count(), m);
    for (int i = 0; i < count(); ++i) std::copy(obs_.col(i).data(), obs_.col(i).data() + m, a.mutable_data() + size_t(i) * m);
    return a;
  }

  std::vector<std::unique_ptr<Env>> envs_;
  Eigen::MatrixXd obs_;  // observations x count
  std::vector<EpisodeSeeds> seeds_;
  std::vector<StepResult> results_;
  std::vector<bool> ended_;
  std::unique_ptr<RolloutPool> pool_;
  bool started_ = false;
};

// A policy file: its env, and its mean action for observations (one row or many).
class PyPolicy {
 public:
  explicit PyPolicy(const std::string& path) : file_(loadPolicy(path)) {}
  const std::string& env() const { return file_.env; }
  py::dict envOptions() const {
    py::dict d;
    if (!file_.envOptions.character.empty()) d["character"] = file_.envOptions.character;
    if (!file_.envOptions.reference.empty()) d["reference"] = file_.envOptions.reference;
    return d;
  }
  int observations() const { return file_.policy.observations(); }
  int actions() const { return file_.policy.actions(); }

  py::array_t<double> act(const Array& obs) {
    const int m = observations(), n = actions();
    const bool batch = obs.ndim() == 2;
    if ((obs.ndim() != 1 && !batch) || obs.shape(obs.ndim() - 1) != m)
      throw std::invalid_argument("observation of shape " + shapeText(obs) + ", the policy takes (" + std::to_string(m) +
                                  ",) or (N, " + std::to_string(m) + ")");
    const py::ssize_t rows = batch ? obs.shape(0) : 1;
    py::array_t<double> out = batch ? newMatrix(rows, n) : newArray<double>(n);
    Eigen::VectorXd x(m), mean(n), logStd(n);
    for (py::ssize_t r = 0; r < rows; ++r) {
      const Eigen::Map<const Eigen::VectorXd> o(obs.data() + r * m, m);
      if (file_.normalized) file_.normalizer.normalize(o, x);
      else x = o;
      file_.policy.infer(x, mean, logStd);
      std::copy(mean.data(), mean.data() + n, out.mutable_data() + r * n);
    }
    return out;
  }

 private:
  PolicyFile file_;
};

}  // namespace

PYBIND11_MODULE(_sparring, m) {
  m.doc() = "Native core of the sparring lab: envs, batched envs and policy files";
  py::register_exception<AssetError>(m, "AssetError", PyExc_ValueError);
  m.def("env_names", &envNames, "Names of the lab's envs");
  m.def("default_assets", &assetDir, "The assets folder (SPARRING_ASSETS, else the build's)");
  m.def("mix_seed", [](uint64_t a, uint64_t b) { return mixSeed(a, b); }, "The seed of the b-th unseeded episode after seed a");

  py::class_<PyEnv>(m, "Env")
      .def(py::init<const std::string&, const std::string&, const py::dict&>(), py::arg("name"), py::arg("assets"),
           py::arg("options") = py::dict())
      .def_property_readonly("observations", [](const PyEnv& e) { return e.spec().observations; })
      .def_property_readonly("actions", [](const PyEnv& e) { return e.spec().actions; })
      .def_property_readonly("low", [](const PyEnv& e) { return toArray(e.spec().low); })
      .def_property_readonly("high", [](const PyEnv& e) { return toArray(e.spec().high); })
      .def_property_readonly("max_steps", [](const PyEnv& e) { return e.spec().maxSteps; })
      .def_property_readonly("step_seconds", [](const PyEnv& e) { return e.spec().stepSeconds; })
      .def("reset", &PyEnv::reset, py::arg("seed") = py::none())
      .def("step", &PyEnv::step, py::arg("action"))
      .def("state_names", &PyEnv::stateNames)
      .def("state", &PyEnv::state)
      .def_property_readonly("has_world", &PyEnv::hasWorld)
      .def("world", &PyEnv::world, "The env's world as a capsule for sparring._render (valid while the env lives)");

  py::class_<PyBatchEnv>(m, "BatchEnv")
      .def(py::init<const std::string&, const std::string&, const py::dict&, int, int>(), py::arg("name"),
           py::arg("assets"), py::arg("options"), py::arg("num_envs"), py::arg("threads") = 1)
      .def_property_readonly("num_envs", &PyBatchEnv::count)
      .def_property_readonly("observations", [](const PyBatchEnv& e) { return e.spec().observations; })
      .def_property_readonly("actions", [](const PyBatchEnv& e) { return e.spec().actions; })
      .def_property_readonly("low", [](const PyBatchEnv& e) { return toArray(e.spec().low); })
      .def_property_readonly("high", [](const PyBatchEnv& e) { return toArray(e.spec().high); })
      .def("reset", &PyBatchEnv::reset, py::arg("seeds"))
      .def("step", &PyBatchEnv::step, py::arg("actions"));

  py::class_<PyPolicy>(m, "Policy")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_property_readonly("env", &PyPolicy::env)
      .def_property_readonly("env_options", &PyPolicy::envOptions)
      .def_property_readonly("observations", &PyPolicy::observations)
      .def_property_readonly("actions", &PyPolicy::actions)
      .def("act", &PyPolicy::act, py::arg("observation"), "The policy's mean action (deterministic)");
}
