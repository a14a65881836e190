#include "lab/train_parameters.h"

#include <stdexcept>

#include "controllers/envs/env_registry.h"
#include "controllers/learning/env.h"
#include "controllers/locomotion/imitation_env.h"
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
          return std::string(e.what());
        }
      },
      description);
}

struct Declare {
  std::vector<TrainParameter>& table;

  // showDefault: the CLI help shows the member's default (otherwise it means "the algorithm's").
  template <class T>
  TrainParameter& operator()(const char* name, T TrainOptions::*member, const char* help, CLI::Validator check,
                             bool showDefault = false) {
    TrainParameter p;
    p.name = name;
    p.json = name;
    for (char& c : p.json)
      if (c == '-') c = '_';
    p.help = help;
    p.addOption = [name = std::string(name), member, help = std::string(help), check, showDefault](CLI::App& app,
                                                                                                    TrainOptions& o) {
      auto* opt = app.add_option("--" + name, o.*member, help)->check(check);
      if (showDefault) opt->capture_default_str();
    };
    p.parse = [name = std::string(name), member, check](TrainOptions& o, const std::string& text) {
      std::string checked = text;
      if (const std::string error = check(checked); !error.empty())
        throw std::invalid_argument("--" + name + ": " + error);
      o.*member = parseValue<T>(name, text);
    };
    p.toJson = [member](const TrainOptions& o) { return nlohmann::json(o.*member); };
    p.fromJson = [member](TrainOptions& o, const JsonField& f) { o.*member = readJson<T>(f); };
    table.push_back(std::move(p));
    return table.back();
  }
};

std::vector<TrainParameter> declare() {
  using S = TrainParameter::Scope;
  std::vector<TrainParameter> t;
  t.reserve(32);
  Declare d{t};
  std::string envs;
  for (const auto& n : envNames()) envs += (envs.empty() ? "" : ", ") + n;
  static const std::string envHelp = "Environment (" + envs + ")";
  d("env", &TrainOptions::env, envHelp.c_str(), CLI::Validator(), true);  // checked by makeEnv, with the list
  d("algo", &TrainOptions::algo, "ppo, ppo-cma or ppo-cma-m", CLI::IsMember({"ppo", "ppo-cma", "ppo-cma-m"}), true);
  d("preset", &TrainOptions::preset,
    "Named settings in place of the algorithm's defaults: sil (Publication II's PPO: 64x64 tanh, N 4096, lr 1e-4, "
    "25 epochs of 256, value weight 1, no normalization); other options still override it",
    CLI::IsMember({"sil"}))
      .inJsonSinceV1 = false;
  d("steps", &TrainOptions::steps, "Environment steps to train for", CLI::Range(1L, 1000000000L), true);
  d("seed", &TrainOptions::seed, "Seed", CLI::Validator(), true);
  d("envs", &TrainOptions::envs, "Parallel environments (default: 1)", CLI::Range(1, 256)).sweepable = true;
  d("threads", &TrainOptions::threads, "Worker threads stepping the environments", CLI::Range(1, 64), true);
  d("iteration-steps", &TrainOptions::iterationSteps, "N: steps per iteration (default: PPO 2048, PPO-CMA 4000)",
    CLI::Range(1, 10000000)).sweepable = true;
  auto& history = d("history", &TrainOptions::history, "H: PPO-CMA's variance history in iterations (default 9)",
                    CLI::Range(1, 1000));
  history.sweepable = true, history.scope = S::PpoCma;
  auto& clip = d("clip", &TrainOptions::clip, "PPO's clip epsilon (default 0.2)", CLI::Range(1e-6, 10.0));
  clip.sweepable = true, clip.scope = S::Ppo;
  auto& lr = d("lr", &TrainOptions::learningRate, "Adam learning rate (default: PPO 3e-4, PPO-CMA 5e-4)",
               CLI::Range(1e-8, 1.0));
  lr.sweepable = true, lr.json = "learning_rate";
  d("gamma", &TrainOptions::gamma, "Discount (default 0.99)", CLI::Range(1e-6, 1.0)).sweepable = true;
  d("lambda", &TrainOptions::lambda, "GAE lambda (default 0.95)", CLI::Range(1e-6, 1.0)).sweepable = true;
  auto& loss = d("critic-loss", &TrainOptions::criticLoss, "Critic loss: l1 (PPO-CMA's code) or l2 (default)",
                 CLI::IsMember({"l1", "l2"}));
  loss.sweepable = true, loss.inJsonSinceV1 = false;
  auto& returnLambda = d("return-lambda", &TrainOptions::returnLambda,
                         "Lambda of the critic's targets, 1 = Monte Carlo (default: the GAE lambda)", CLI::Range(0.0, 1.0));
  returnLambda.sweepable = true, returnLambda.inJsonSinceV1 = false;
  auto& scaling = d("observation-scaling", &TrainOptions::observationScaling,
                    "running (mean and sd, updated every step; default) or shrinking (PPO-CMA's code: no centring, a "
                    "scale that only shrinks, updated once per iteration)",
                    CLI::IsMember({"running", "shrinking"}));
  scaling.sweepable = true, scaling.inJsonSinceV1 = false;
  auto& epochs = d("epochs", &TrainOptions::epochs, "PPO epochs per iteration (default 10)", CLI::Range(1, 1000));
  epochs.sweepable = true, epochs.scope = S::Ppo;
  d("minibatch", &TrainOptions::minibatch, "Minibatch size (default: PPO 64, PPO-CMA 512)", CLI::Range(1, 1000000))
      .sweepable = true;
  auto& updates = d("update-steps", &TrainOptions::updateSteps,
                    "PPO-CMA Adam steps per network and iteration (default 100)", CLI::Range(1, 100000));
  updates.sweepable = true, updates.scope = S::PpoCma;
  d("hidden", &TrainOptions::hidden, "Hidden layer widths, e.g. 64,64 (default: PPO 64,64; PPO-CMA 128,128)",
    CLI::Validator());
  d("init-std", &TrainOptions::initStd, "Initial policy std in half action ranges (default 0.5)", CLI::Range(1e-4, 10.0))
      .sweepable = true;
  d("eval-every", &TrainOptions::evalEvery, "Deterministic evaluation every K iterations", CLI::Range(1, 100000), true);
  d("eval-episodes", &TrainOptions::evalEpisodes, "Episodes per evaluation", CLI::Range(1, 10000), true);
  d("snapshot-every", &TrainOptions::snapshotEvery, "Policy snapshot every K iterations", CLI::Range(1, 100000), true);
  // env imitate (self-imitation locomotion, part 2).
  d("character", &TrainOptions::character, "imitate: the character whose gait to imitate (wolf, orc, mech)", CLI::Validator())
      .inJsonSinceV1 = false;
  d("reference", &TrainOptions::reference, "imitate: the cycle file (sparring-lab gait writes DIR/cycle.json)", CLI::Validator())
      .inJsonSinceV1 = false;
  static const CLI::Validator termination = parsedBy(parseTermination, "curriculum|curriculum:FROM:TO|none|constant:X");
  auto& term = d("termination", &TrainOptions::termination,
                 "imitate: end an episode on a low step reward: curriculum (0.75 falling to 0.5), curriculum:FROM:TO, none or constant:X",
                 termination, true);
  term.sweepable = true, term.inJsonSinceV1 = false;
  auto& termIterations = d("termination-iterations", &TrainOptions::terminationIterations,
                           "imitate: training iterations over which the curriculum falls (the paper's 5000)",
                           CLI::Range(1L, 1000000000L), true);
  termIterations.sweepable = true, termIterations.inJsonSinceV1 = false;
  static const CLI::Validator pushes = parsedBy(parsePushes, "off|on|FMIN:FMAX:IMIN:IMAX");
  auto& push = d("pushes", &TrainOptions::pushes,
                 "imitate: random pushes while training: off, on (200-500 N every 60-150 steps, as released) or "
                 "FMIN:FMAX:IMIN:IMAX (newtons, steps); evaluations are not pushed",
                 pushes, true);
  push.sweepable = true, push.inJsonSinceV1 = false;
  auto& grace = d("push-grace", &TrainOptions::pushGrace,
                  "imitate: for this many steps after a push a low step reward ends no episode (a fall still does)",
                  CLI::Range(0, 100000), true);
  grace.sweepable = true, grace.inJsonSinceV1 = false;
  auto& repeat = d("action-repeat", &TrainOptions::actionRepeat,
                   "ODE locomotion envs: hold each action for K env steps, the episode as long in seconds (the LLC paper's "
                   "10 Hz: 12)",
                   CLI::Range(1, 1000));
  repeat.sweepable = true, repeat.inJsonSinceV1 = false;
  auto& task = d("task", &TrainOptions::task,
                 "The env's task instead of its reward: pendulum thesis; ODE locomotion envs walk, run, walkbwd, balance, "
                 "standup (the LLC paper's)",
                 CLI::Validator());
  task.sweepable = true, task.inJsonSinceV1 = false;
  auto& llc = d("llc", &TrainOptions::llc,
                "ODE locomotion envs: act through this LLC (sparring-lab llc writes DIR/llc.json): actions become its H "
                "target states; the action repeat is the LLC's",
                CLI::Validator());
  llc.sweepable = true, llc.inJsonSinceV1 = false;
  // The update and the policy's noise.
  auto& precision = d("precision", &TrainOptions::precision,
                      "The update's arithmetic: single (float kernels, AVX2 where the CPU has it) or double", CLI::IsMember({"single", "double"}), true);
  precision.sweepable = true, precision.inJsonSinceV1 = false;
  auto& anneal = d("anneal-iterations", &TrainOptions::annealIterations,
                   "K > 0: the learning rate and PPO's clip fall by max(1 - iteration / K, 1e-3), as Publication II's code (5000); "
                   "0: the learning rate falls linearly to 0 at --steps", CLI::Range(0L, 1000000000L), true);
  anneal.sweepable = true, anneal.inJsonSinceV1 = false;
  auto& policyStd = d("policy-std", &TrainOptions::policyStd, "The policy's std: learned, or fixed at --init-std",
                      CLI::IsMember({"learned", "fixed"}), true);
  policyStd.sweepable = true, policyStd.inJsonSinceV1 = false;
  auto& normalize = d("normalize-observations", &TrainOptions::normalizeObservations,
                      "on or off: scale observations by a running mean and std (default: the algorithm's, off under --preset sil)",
                      CLI::IsMember({"on", "off"}));
  normalize.sweepable = true, normalize.inJsonSinceV1 = false;
  // imitate: episodes, observations, actions and the task term.
  auto& maxSteps = d("max-steps", &TrainOptions::maxSteps,
                     "imitate: the training episodes' time limit in steps (default: the env's, 100 = 3.3 s; evaluations last 20 s)",
                     CLI::Range(1, 100000000));
  maxSteps.sweepable = true, maxSteps.inJsonSinceV1 = false;
  auto& maxStart = d("max-steps-start", &TrainOptions::maxStepsStart,
                     "imitate: anneal the time limit from this many steps up to --max-steps over --max-steps-iterations",
                     CLI::Range(1, 100000000));
  maxStart.sweepable = true, maxStart.inJsonSinceV1 = false;
  auto& maxIterations = d("max-steps-iterations", &TrainOptions::maxStepsIterations,
                          "imitate: training iterations over which the time limit grows", CLI::Range(1L, 1000000000L));
  maxIterations.sweepable = true, maxIterations.inJsonSinceV1 = false;
  auto& observation = d("observation", &TrainOptions::observation,
                        "imitate: released (section A1's state and the phase) or heading (DeepMimic's: in the heading frame, with the "
                        "root's velocity, the walking direction and the phase as cos, sin)",
                        CLI::IsMember({"released", "heading"}), true);
  observation.sweepable = true, observation.inJsonSinceV1 = false;
  auto& actions = d("actions", &TrainOptions::actions,
                    "imitate: target (target angles over the joint ranges, as released) or residual (corrections to the "
                    "reference's own targets)",
                    CLI::IsMember({"target", "residual"}), true);
  actions.sweepable = true, actions.inJsonSinceV1 = false;
  auto& scale = d("residual-scale", &TrainOptions::residualScale,
                  "imitate, residual actions: an action of 1 moves the target this share of the joint's half range",
                  CLI::Range(1e-3, 2.0), true);
  scale.sweepable = true, scale.inJsonSinceV1 = false;
  auto& speed = d("task-speed", &TrainOptions::taskSpeed,
                  "imitate: the task term's speed: m/s, or reference (the cycle's own); default 1 m/s as released", CLI::Validator());
  speed.sweepable = true, speed.inJsonSinceV1 = false;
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
