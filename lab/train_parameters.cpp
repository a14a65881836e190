#include "lab/train_parameters.h"

#include <algorithm>
#include <stdexcept>

#include "controllers/envs/env_registry.h"
#include "controllers/learning/env.h"
#include "controllers/locomotion/imitation_env.h"
#include "lab/tools.h"
#include "lab/train.h"

namespace sparring::lab {
namespace {

template <class T>
T parseValue(const std::string& name, const std::string& text) {
  if constexpr (std::is_same_v<T, std::string>) {
    return text;
  } else {
    size_t used = 0;
    T v{};
    try {
      if constexpr (std::is_floating_point_v<T>) v = static_cast<T>(std::stod(text, &used));
      else v = static_cast<T>(std::stoll(text, &used));
    } catch (const std::exception&) {
      used = 0;
    }
    if (text.empty() || used != text.size())
      throw std::invalid_argument("--" + name + ": '" + text + "' is not " +
                                  (std::is_floating_point_v<T> ? "a number" : "a whole number"));
    return v;
  }
}

template <class T>
T readJson(const JsonField& f) {
  if constexpr (std::is_same_v<T, std::string>) return f.string();
  else if constexpr (std::is_floating_point_v<T>) return static_cast<T>(f.number());
  else if constexpr (std::is_same_v<T, int>) return f.integer();
  else return static_cast<T>(f.number());  // long, uint64_t: beyond int
}

// A validator that accepts what a parser accepts, with the parser's message otherwise.
template <class Parser>
CLI::Validator parsedBy(Parser parse, const std::string& description) {
  return CLI::Validator(
      [parse](std::string& text) {
        try {
          parse(text);
          return std::string();
        } catch (const std::exception& e) {
          const std::string what = e.what();  // CLI11 names the option itself
          const size_t named = what.rfind("--", 0) == 0 ? what.find(": ") : std::string::npos;
          return named == std::string::npos ? what : what.substr(named + 2);
        }
      },
      description);
}

std::string checked(const std::string& name, const CLI::Validator& check, const std::string& text) {
  std::string copy = text;
  if (const std::string error = check(copy); !error.empty()) throw std::invalid_argument("--" + name + ": " + error);
  return text;
}

// Where a run or env value lives in TrainRunOptions.
template <class T>
struct Field {
  T TrainRunOptions::*own = nullptr;
  T EnvOptions::*env = nullptr;  // a member of TrainRunOptions::envOptions instead
  T& operator()(TrainRunOptions& o) const { return env ? o.envOptions.*env : o.*own; }
  const T& operator()(const TrainRunOptions& o) const { return env ? o.envOptions.*env : o.*own; }
};

// A trainer setting: how a given value changes the config, and what the config holds.
template <class T>
struct Setting {
  std::function<void(TrainerOptions&, const T&)> set;
  std::function<T(const TrainerOptions&)> get;
};

template <class T>
Setting<T> member(T TrainerOptions::*m) {
  return {[m](TrainerOptions& c, const T& v) { c.*m = v; }, [m](const TrainerOptions& c) { return c.*m; }};
}

// A setting named by words: "l1" or "l2" for an enum, "on" or "off" for a flag.
template <class E>
Setting<std::string> words(E TrainerOptions::*m, std::vector<std::pair<std::string, E>> names) {
  return {[m, names](TrainerOptions& c, const std::string& v) {
            for (const auto& [word, value] : names)
              if (word == v) c.*m = value;
          },
          [m, names](const TrainerOptions& c) {
            for (const auto& [word, value] : names)
              if (value == c.*m) return word;
            return std::string();
          }};
}

std::string joinWidths(const std::vector<int>& widths) {
  std::string s;
  for (int w : widths) s += (s.empty() ? "" : ",") + std::to_string(w);
  return s;
}

// A config.json value as the CLI text that gives it.
std::string textOf(const nlohmann::json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

struct Declare {
  std::vector<TrainParameter>& table;

  TrainParameter& row(const char* name, const char* help) {
    TrainParameter p;
    p.name = name;
    p.json = name;
    for (char& c : p.json)
      if (c == '-') c = '_';
    p.help = help;
    table.push_back(std::move(p));
    return table.back();
  }

  // A run's or env's value. showDefault: the CLI help shows the member's default.
  template <class T>
  TrainParameter& operator()(const char* name, Field<T> field, const char* help, CLI::Validator check, bool showDefault = false) {
    TrainParameter& p = row(name, help);
    p.addOption = [name = std::string(name), field, check, showDefault](CLI::App& app, TrainRunOptions& o, const std::string& help) {
      auto* opt = app.add_option("--" + name, field(o), help)->check(check);
      if (showDefault) opt->capture_default_str();
    };
    p.parse = [name = std::string(name), field, check](TrainRunOptions& o, const std::string& text) {
      field(o) = parseValue<T>(name, checked(name, check, text));
    };
    p.toJson = [field](const TrainRunOptions& o, const TrainerOptions&) { return nlohmann::json(field(o)); };
    p.fromJson = [field](TrainRunOptions& o, const JsonField& f) { field(o) = readJson<T>(f); };
    return p;
  }

  // A trainer setting: the CLI records a given value; the config's default stands otherwise.
  template <class T>
  TrainParameter& trainer(const char* name, Setting<T> setting, const char* help, CLI::Validator check) {
    TrainParameter& p = row(name, help);
    p.ofTrainer = true;
    p.addOption = [name = std::string(name), check](CLI::App& app, TrainRunOptions& o, const std::string& help) {
      const char* type = std::is_integral_v<T> ? "INT" : std::is_floating_point_v<T> ? "FLOAT" : "TEXT";
      app.add_option_function<std::string>("--" + name, [&o, name](const std::string& v) { o.trainer[name] = v; }, help)
          ->type_name(type)
          ->check(check);
    };
    p.parse = [name = std::string(name), check](TrainRunOptions& o, const std::string& text) {
      parseValue<T>(name, checked(name, check, text));
      o.trainer[name] = text;
    };
    p.apply = [name = std::string(name), setting](TrainerOptions& c, const std::string& text) { setting.set(c, parseValue<T>(name, text)); };
    p.toJson = [setting](const TrainRunOptions&, const TrainerOptions& c) { return nlohmann::json(setting.get(c)); };
    p.fromJson = [name = std::string(name), check](TrainRunOptions& o, const JsonField& f) {
      const std::string text = textOf(f.raw());
      try {
        parseValue<T>(name, checked(name, check, text));
      } catch (const std::invalid_argument& e) {
        f.fail(e.what());
      }
      o.trainer[name] = text;
    };
    return p;
  }
};

// " 0.2", or ": PPO 64, PPO-CMA 512": what each algorithm (and the sil preset) the
// parameter applies to starts from, read from TrainerOptions's defaults themselves.
std::string trainerDefaults(const TrainParameter& p) {
  const std::pair<const char*, TrainerOptions> starts[] = {{"PPO", TrainerOptions::defaults(Algorithm::Ppo)},
                                                          {"PPO-CMA", TrainerOptions::defaults(Algorithm::PpoCma)},
                                                          {"sil", TrainerOptions::selfImitation()}};
  std::vector<std::pair<std::string, std::string>> groups;  // value, who starts from it
  for (const auto& [who, config] : starts) {
    if (!p.appliesTo(std::string(who) == "PPO-CMA" ? "ppo-cma" : "ppo")) continue;
    const std::string value = textOf(p.toJson(TrainRunOptions{}, config));
    auto g = std::find_if(groups.begin(), groups.end(), [&](const auto& x) { return x.first == value; });
    if (g == groups.end()) groups.push_back({value, who});
    else g->second += std::string(" and ") + who;
  }
  if (groups.size() == 1) return " " + groups[0].first;
  std::string text;
  for (const auto& [value, who] : groups) text += (text.empty() ? ": " : ", ") + who + " " + value;
  return text;
}

template <class T>
Field<T> run(T TrainRunOptions::*m) {
  return {m, nullptr};
}
template <class T>
Field<T> env(T EnvOptions::*m) {
  return {nullptr, m};
}

std::vector<TrainParameter> declare() {
  using S = TrainParameter::Scope;
  using C = TrainerOptions;
  std::vector<TrainParameter> t;
  t.reserve(48);
  Declare d{t};
  std::string envs;
  for (const auto& n : envNames()) envs += (envs.empty() ? "" : ", ") + n;
  static const std::string envHelp = "Environment (" + envs + ")";
  // The run.
  d("env", run(&TrainRunOptions::env), envHelp.c_str(), CLI::Validator(), true);  // checked by makeEnv, with the list
  d("algo", run(&TrainRunOptions::algo), "ppo, ppo-cma or ppo-cma-m", CLI::IsMember({"ppo", "ppo-cma", "ppo-cma-m"}), true);
  d("preset", run(&TrainRunOptions::preset),
    "Named settings in place of the algorithm's defaults: sil (Publication II's PPO: 64x64 tanh, N 4096, lr 1e-4, "
    "25 epochs of 256, value weight 1, no normalization); other options still override it",
    CLI::IsMember({"sil"}))
      .inJsonSinceV1 = false;
  d("steps", run(&TrainRunOptions::steps), "Environment steps to train for", CLI::Range(1L, 1000000000L), true);
  d("seed", run(&TrainRunOptions::seed), "Seed", CLI::Validator(), true);
  d("threads", run(&TrainRunOptions::threads), "Worker threads stepping the environments", CLI::Range(1, 64), true);
  d("eval-every", run(&TrainRunOptions::evalEvery), "Deterministic evaluation every K iterations", CLI::Range(1, 100000), true);
  d("eval-episodes", run(&TrainRunOptions::evalEpisodes), "Episodes per evaluation", CLI::Range(1, 10000), true);
  d("snapshot-every", run(&TrainRunOptions::snapshotEvery), "Policy snapshot every K iterations", CLI::Range(1, 100000), true);

  // The trainer: each algorithm's defaults are TrainerOptions::defaults' (and the preset's).
  d.trainer("envs", member(&C::envs), "Parallel environments", CLI::Range(1, 256)).sweepable = true;
  d.trainer("iteration-steps", member(&C::iterationSteps), "N: steps per iteration",
            CLI::Range(1, 10000000))
      .sweepable = true;
  auto& history = d.trainer("history", member(&C::history), "H: PPO-CMA's variance history in iterations",
                            CLI::Range(1, 1000));
  history.sweepable = true, history.scope = S::PpoCma;
  auto& clip = d.trainer("clip", member(&C::clip), "PPO's clip epsilon", CLI::Range(1e-6, 10.0));
  clip.sweepable = true, clip.scope = S::Ppo;
  auto& lr = d.trainer("lr", member(&C::learningRate), "Adam learning rate",
                       CLI::Range(1e-8, 1.0));
  lr.sweepable = true, lr.json = "learning_rate";
  d.trainer("gamma", member(&C::gamma), "Discount", CLI::Range(1e-6, 1.0)).sweepable = true;
  d.trainer("lambda", member(&C::lambda), "GAE lambda", CLI::Range(1e-6, 1.0)).sweepable = true;
  auto& loss = d.trainer("critic-loss", words(&C::criticLoss, {{"l1", CriticLoss::Absolute}, {"l2", CriticLoss::Squared}}),
                         "Critic loss: l1 (PPO-CMA's code) or l2", CLI::IsMember({"l1", "l2"}));
  loss.sweepable = true, loss.inJsonSinceV1 = false;
  // Written as the lambda in use, so that config.json says what the critic learned from.
  const Setting<double> returnLambdaSetting{[](C& c, const double& v) { c.returnLambda = v; },
                                            [](const C& c) { return c.returnLambda < 0 ? c.lambda : c.returnLambda; }};
  auto& returnLambda = d.trainer("return-lambda", returnLambdaSetting,
                                 "Lambda of the critic's targets, 1 = Monte Carlo (default: the GAE lambda)", CLI::Range(0.0, 1.0));
  returnLambda.sweepable = true, returnLambda.inJsonSinceV1 = false;
  auto& scaling = d.trainer("observation-scaling",
                            words(&C::observationScaling, {{"running", ObservationScaling::Running}, {"shrinking", ObservationScaling::Shrinking}}),
                            "running (mean and sd, updated every step) or shrinking (PPO-CMA's code: no centring, a "
                            "scale that only shrinks, updated once per iteration)",
                            CLI::IsMember({"running", "shrinking"}));
  scaling.sweepable = true, scaling.inJsonSinceV1 = false;
  auto& epochs = d.trainer("epochs", member(&C::epochs), "PPO epochs per iteration", CLI::Range(1, 1000));
  epochs.sweepable = true, epochs.scope = S::Ppo;
  const Setting<int> minibatch{[](C& c, const int& v) { c.minibatch = c.cmaMinibatch = v; },
                               [](const C& c) { return c.algorithm == Algorithm::Ppo ? c.minibatch : c.cmaMinibatch; }};
  d.trainer("minibatch", minibatch, "Minibatch size", CLI::Range(1, 1000000)).sweepable = true;
  auto& updates = d.trainer("update-steps", member(&C::updateSteps), "PPO-CMA Adam steps per network and iteration",
                            CLI::Range(1, 100000));
  updates.sweepable = true, updates.scope = S::PpoCma;
  static const CLI::Validator widths = parsedBy(parseWidths, "W1,W2,...");
  const Setting<std::string> hidden{[](C& c, const std::string& v) { c.policy.hidden = c.valueHidden = parseWidths(v); },
                                    [](const C& c) { return joinWidths(c.policy.hidden); }};
  d.trainer("hidden", hidden, "Hidden layer widths, e.g. 64,64", widths);
  const Setting<double> initStd{[](C& c, const double& v) { c.policy.initStd = v; }, [](const C& c) { return c.policy.initStd; }};
  d.trainer("init-std", initStd, "Initial policy std in half action ranges",
            CLI::Range(1e-4, 10.0))
      .sweepable = true;
  auto& precision = d.trainer("precision", words(&C::precision, {{"single", Precision::Single}, {"double", Precision::Double}}),
                              "The update's arithmetic: single (float kernels, AVX2 where the CPU has it) or double",
                              CLI::IsMember({"single", "double"}));
  precision.sweepable = true, precision.inJsonSinceV1 = false;
  auto& anneal = d.trainer("anneal-iterations", member(&C::annealIterations),
                           "K > 0: the learning rate and PPO's clip fall by max(1 - iteration / K, 1e-3), as Publication II's code "
                           "(5000); 0: the learning rate falls linearly to 0 at --steps",
                           CLI::Range(0L, 1000000000L));
  anneal.sweepable = true, anneal.inJsonSinceV1 = false;
  auto& policyStd = d.trainer("policy-std", words(&C::learnStd, {{"learned", true}, {"fixed", false}}),
                              "The policy's std: learned, or fixed at --init-std", CLI::IsMember({"learned", "fixed"}));
  policyStd.sweepable = true, policyStd.inJsonSinceV1 = false;
  auto& normalize = d.trainer("normalize-observations", words(&C::normalizeObservations, {{"on", true}, {"off", false}}),
                              "on or off: scale observations by a running mean and std",
                              CLI::IsMember({"on", "off"}));
  normalize.sweepable = true, normalize.inJsonSinceV1 = false;

  // The env (imitate: self-imitation locomotion; ODE locomotion envs; pendulum's task).
  d("character", env(&EnvOptions::character), "imitate: the character whose gait to imitate (wolf, orc, mech)", CLI::Validator())
      .inJsonSinceV1 = false;
  d("reference", env(&EnvOptions::reference), "imitate: the cycle file (sparring-lab gait writes DIR/cycle.json)", CLI::Validator())
      .inJsonSinceV1 = false;
  static const CLI::Validator termination = parsedBy(parseTermination, "curriculum|curriculum:FROM:TO|none|constant:X");
  auto& term = d("termination", env(&EnvOptions::termination),
                 "imitate: end an episode on a low step reward: curriculum (0.75 falling to 0.5), curriculum:FROM:TO, none or constant:X",
                 termination, true);
  term.sweepable = true, term.inJsonSinceV1 = false;
  auto& termIterations = d("termination-iterations", env(&EnvOptions::terminationIterations),
                           "imitate: training iterations over which the curriculum falls (the paper's 5000)",
                           CLI::Range(1L, 1000000000L), true);
  termIterations.sweepable = true, termIterations.inJsonSinceV1 = false;
  static const CLI::Validator pushes = parsedBy(parsePushes, "off|on|FMIN:FMAX:IMIN:IMAX");
  auto& push = d("pushes", env(&EnvOptions::pushes),
                 "imitate: random pushes while training: off, on (200-500 N every 60-150 steps, as released) or "
                 "FMIN:FMAX:IMIN:IMAX (newtons, steps); evaluations are not pushed",
                 pushes, true);
  push.sweepable = true, push.inJsonSinceV1 = false;
  auto& grace = d("push-grace", env(&EnvOptions::pushGrace),
                  "imitate: for this many steps after a push a low step reward ends no episode (a fall still does)",
                  CLI::Range(0, 100000), true);
  grace.sweepable = true, grace.inJsonSinceV1 = false;
  auto& repeat = d("action-repeat", env(&EnvOptions::actionRepeat),
                   "ODE locomotion envs: hold each action for K env steps, the episode as long in seconds (the LLC paper's "
                   "10 Hz: 12)",
                   CLI::Range(1, 1000));
  repeat.sweepable = true, repeat.inJsonSinceV1 = false;
  auto& task = d("task", env(&EnvOptions::task),
                 "The env's task instead of its reward: pendulum thesis; ODE locomotion envs walk, run, walkbwd, balance, "
                 "standup (the LLC paper's)",
                 CLI::Validator());
  task.sweepable = true, task.inJsonSinceV1 = false;
  auto& llc = d("llc", env(&EnvOptions::llc),
                "ODE locomotion envs: act through this LLC (sparring-lab llc writes DIR/llc.json): actions become its H "
                "target states; the action repeat is the LLC's",
                CLI::Validator());
  llc.sweepable = true, llc.inJsonSinceV1 = false;
  auto& maxSteps = d("max-steps", env(&EnvOptions::maxSteps),
                     "imitate: the training episodes' time limit in steps (default: the env's, 100 = 3.3 s; evaluations last 20 s)",
                     CLI::Range(1, 100000000));
  maxSteps.sweepable = true, maxSteps.inJsonSinceV1 = false;
  auto& maxStart = d("max-steps-start", env(&EnvOptions::maxStepsStart),
                     "imitate: anneal the time limit from this many steps up to --max-steps over --max-steps-iterations",
                     CLI::Range(1, 100000000));
  maxStart.sweepable = true, maxStart.inJsonSinceV1 = false;
  auto& maxIterations = d("max-steps-iterations", env(&EnvOptions::maxStepsIterations),
                          "imitate: training iterations over which the time limit grows", CLI::Range(1L, 1000000000L));
  maxIterations.sweepable = true, maxIterations.inJsonSinceV1 = false;
  auto& observation = d("observation", env(&EnvOptions::observation),
                        "imitate: released (section A1's state and the phase) or heading (DeepMimic's: in the heading frame, with the "
                        "root's velocity, the walking direction and the phase as cos, sin)",
                        CLI::IsMember({"released", "heading"}), true);
  observation.sweepable = true, observation.inJsonSinceV1 = false;
  auto& actions = d("actions", env(&EnvOptions::actions),
                    "imitate: target (target angles over the joint ranges, as released) or residual (corrections to the "
                    "reference's own targets)",
                    CLI::IsMember({"target", "residual"}), true);
  actions.sweepable = true, actions.inJsonSinceV1 = false;
  auto& scale = d("residual-scale", env(&EnvOptions::residualScale),
                  "imitate, residual actions: an action of 1 moves the target this share of the joint's half range",
                  CLI::Range(1e-3, 2.0), true);
  scale.sweepable = true, scale.inJsonSinceV1 = false;
  auto& speed = d("task-speed", env(&EnvOptions::taskSpeed),
                  "imitate: the task term's speed: m/s, or reference (the cycle's own); default 1 m/s as released", CLI::Validator());
  speed.sweepable = true, speed.inJsonSinceV1 = false;
  for (TrainParameter& p : t)
    if (p.ofTrainer && p.help.find("(default") == std::string::npos) p.help += " (default" + trainerDefaults(p) + ")";
  return t;
}

}  // namespace

bool TrainParameter::appliesTo(const std::string& algo) const {
  switch (scope) {
    case Scope::All: return true;
    case Scope::Ppo: return algo == "ppo";
    case Scope::PpoCma: return algo != "ppo";
  }
  return true;
}

const std::vector<TrainParameter>& trainParameters() {
  static const std::vector<TrainParameter> table = declare();
  return table;
}

std::string sweepableParameterNames() {
  std::string names;
  for (const auto& p : trainParameters())
    if (p.sweepable) names += (names.empty() ? "" : ", ") + p.name;
  return names;
}

const TrainParameter& trainParameter(const std::string& name) {
  for (const auto& p : trainParameters())
    if (p.name == name) return p;
  throw std::invalid_argument("unknown parameter '" + name + "' (" + sweepableParameterNames() + ")");
}

}  // namespace sparring::lab
