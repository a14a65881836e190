#include "bench/control.h"

#include <cstdio>
#include <memory>

#include "cli/shared_options.h"
#include "controllers/boxer_settings.h"
#include "bench/common.h"
#include "game/commitment_flags.h"
#include "game/content_options.h"
#include "game/scenarios.h"

namespace sparring::bench {

namespace {

struct ControlOptions {
  ContentOptions content;
  std::string budget, optimizer, json;
  int threads = 2, trials = 20, population = 0, planningIterations = 0;
  double speed = 0, planningRate = 0, duelSeconds = 60;
  uint64_t seed = 1;
  std::vector<int> sweep{15, 30, 60, 120, 240};
  CommitmentFlags commitment;
  CommanderKind commander = CommanderKind::Ai;
};

// "--budget 60" is evaluations per tick, "--budget 12ms" a wall-clock deadline.
void applyBudget(ControllerOptions& s, const std::string& budget) {
  if (budget.empty()) return;
  try {
    if (budget.size() > 2 && budget.substr(budget.size() - 2) == "ms") {
      s.deadlineSeconds = std::stod(budget.substr(0, budget.size() - 2)) / 1000;
      s.evaluationsPerTick = 0;
      if (s.deadlineSeconds <= 0) throw std::invalid_argument("");
    } else {
      s.evaluationsPerTick = std::stoi(budget);
      s.deadlineSeconds = 0;
      if (s.evaluationsPerTick <= 0) throw std::invalid_argument("");
    }
  } catch (const std::exception&) {
    throw CLI::ValidationError("--budget", "expected evaluations per tick (e.g. 60) or a deadline (e.g. 12ms), got '" +
                                               budget + "'");
  }
}

ScenarioOptions makeConfig(const ControlOptions& o) {
  ScenarioOptions c = scenarioConfig(o.content.load());
  applyBudget(c.settings, o.budget);
  if (!o.optimizer.empty()) c.settings.optimizer = parseOptimizerKind(o.optimizer);
  if (o.population > 0) c.settings.population = o.population;
  if (o.planningRate > 0) c.settings.planning.rateHz = o.planningRate;
  if (o.planningIterations > 0) c.settings.planning.solverIterations = o.planningIterations;
  c.settings.seed = o.seed;
  c.settings.commitment = o.commitment.over(c.settings.commitment);
  c.commander = o.commander;
  c.threads = o.threads;
  c.trials = o.trials;
  c.seed = o.seed;
  c.speed = o.speed;
  c.duelSeconds = o.duelSeconds;
  return c;
}

std::string describe(const ScenarioOptions& c) {
  char buf[256];
  const ControllerOptions& s = c.settings;
  std::string budget = c.speed > 0 ? "speed " + std::to_string(c.speed).substr(0, 4) + "x (deadline)"
                       : s.deadlineSeconds > 0 ? std::to_string(int(s.deadlineSeconds * 1000)) + " ms/tick"
                                               : std::to_string(s.evaluationsPerTick) + " evals/tick";
  std::snprintf(buf, sizeof buf, "%s, population %d, %s, %d threads, planning %.0f Hz / %d iterations, seed %llu",
                optimizerName(s.optimizer), s.population, budget.c_str(), c.threads, s.planning.rateHz,
                s.planning.solverIterations, static_cast<unsigned long long>(c.seed));
  return buf + (", commitment " + describeCommitment(s.commitment));
}

nlohmann::json toJson(const ScenarioResult& r, const ScenarioOptions& c) {
  nlohmann::json j = {{"scenario", r.name}, {"trials", r.trials}, {"successes", r.successes},
                      {"success_rate", r.successRate()}, {"median_time_s", r.medianTime},
                      {"evaluations_per_tick", r.evaluationsPerTick}, {"tick_ms_p50", r.tickMsP50},
                      {"tick_ms_p99", r.tickMsP99}, {"config", describe(c)}};
  for (auto& [k, v] : r.extra) j[k] = v;
  return j;
}

void print(const ScenarioResult& r, const ScenarioOptions& c) {
  std::printf("%s: %s\n", r.name.c_str(), describe(c).c_str());
  if (r.name == "duel") {
    std::printf("  %.0f s simulated: red landed %.0f damaging punches, blue %.0f\n", r.extra.at("seconds"),
                r.extra.at("red_hits"), r.extra.at("blue_hits"));
  } else if (r.name == "throughput") {
    std::printf("  %-28s %10.0f\n", "rollouts/s", r.extra.at("rollouts_per_s"));
    std::printf("  %-28s %10.1f\n", "control ticks/s", r.extra.at("control_ticks_per_s"));
    std::printf("  %-28s %10.0f us\n", "one rollout", r.extra.at("rollout_us"));
    std::printf("  %-28s %10.0f us  (%.0f steps/s)\n", "its physics alone", r.extra.at("rollout_physics_us"),
                r.extra.at("physics_steps_per_s"));
    std::printf("  %-28s %9.1f %%  (goal <= 10 %%; World::step vs raw ODE: sparring-bench physics)\n",
                "rollout overhead", 100 * r.extra.at("rollout_overhead_vs_its_physics"));
  } else {
    std::printf("  success %d/%d = %.0f %%, median time %.2f s\n", r.successes, r.trials, 100 * r.successRate(),
                r.medianTime);
  }
  for (auto& [k, v] : r.extra)
    if (r.name == "guard" || r.name == "punch") std::printf("  %-28s %10.2f\n", k.c_str(), v);
  std::printf("  evaluations/tick %.1f, controller ms/tick p50 %.1f p99 %.1f\n", r.evaluationsPerTick, r.tickMsP50,
              r.tickMsP99);
  std::fflush(stdout);
}

void addCommon(CLI::App* cmd, const std::shared_ptr<ControlOptions>& o, bool trials = true) {
  cli::addThreads(*cmd, o->threads, "Rollout threads per controller");
  cmd->add_option("--budget", o->budget, "Per tick: evaluations (60) or a deadline (12ms); default from the settings");
  cmd->add_option("--speed", o->speed, "Game speed: the deadline is the wall time a tick gets, shared by two controllers")
      ->check(CLI::Range(0.01, 10.0));
  cmd->add_option("--optimizer", o->optimizer, "cmaes, lmmaes or sampling (default from the settings)")
      ->check(CLI::IsMember({"cmaes", "lmmaes", "sampling"}));
  cmd->add_option("--population", o->population, "Population size")->check(CLI::Range(4, 4096));
  cmd->add_option("--planning-rate", o->planningRate, "Physics rate inside rollouts (Hz)")->check(CLI::Range(30.0, 2000.0));
  cmd->add_option("--planning-iterations", o->planningIterations, "Solver iterations inside rollouts")->check(CLI::Range(1, 500));
  cli::addSeed(*cmd, o->seed, "Seed");
  if (trials) cmd->add_option("--trials", o->trials, "Trials")->capture_default_str()->check(CLI::Range(1, 100000));
  addContentOptions(*cmd, o->content);
  addCommitmentFlags(*cmd, o->commitment);
  cmd->add_option("--json", o->json, "Also write the results to this JSON file");
}

}  // namespace

void addControlCommands(CLI::App& app) {
  struct Entry {
    const char* name;
    const char* help;
    ScenarioResult (*run)(const ScenarioOptions&);
  };
  static const Entry entries[] = {
      {"reach", "Random reachable hand targets: success = within 5 cm within 1 s", runReach},
      {"punch", "Punches at a passive opponent: hit rate with damaging momentum", runPunch},
      {"guard", "Scripted punch commands at the head: fraction blocked by guarding vs the ready stance", runGuard},
      {"duel", "AI commander vs AI commander: damaging punches each side", runDuel},
      {"throughput", "Rollouts/s, control ticks/s and raw physics steps/s in one run", runThroughput},
  };
  for (const Entry& e : entries) {
    auto o = std::make_shared<ControlOptions>();
    auto* cmd = app.add_subcommand(e.name, e.help);
    addCommon(cmd, o, std::string(e.name) != "duel");
    if (std::string(e.name) == "duel") {
      cmd->add_option("--seconds", o->duelSeconds, "Simulated seconds")->capture_default_str()->check(CLI::Range(1.0, 36000.0));
      cmd->add_option("--commander", o->commander,
                      "Who commands both boxers: ai (the sparring partner, commands that jump now and then) or drag "
                      "(a person's mouse: smooth drags, jabs thrown as flicks)")
          ->transform(CLI::CheckedTransformer(commandersByName()))
          ->default_str(commanderName(o->commander));
    }
    auto run = e.run;
    cmd->callback([o, run] {
      const ScenarioOptions c = makeConfig(*o);
      const ScenarioResult r = run(c);
      print(r, c);
      writeJson(o->json, toJson(r, c));
    });
  }
  auto o = std::make_shared<ControlOptions>();
  auto* sweep = app.add_subcommand("sweep", "Quality against budget: reach and punch success vs evaluations per tick");
  addCommon(sweep, o);
  sweep->add_option("--evaluations", o->sweep, "Budgets to sweep")->capture_default_str();
  sweep->callback([o] {
    nlohmann::json rows = nlohmann::json::array();
    std::printf("%10s %12s %12s %12s %12s %14s\n", "evals/tick", "reach %", "reach s", "punch %", "punch s",
                "ms/tick p50");
    for (int budget : o->sweep) {
      ControlOptions at = *o;
      at.budget = std::to_string(budget);
      const ScenarioOptions c = makeConfig(at);
      const ScenarioResult reach = runReach(c), punch = runPunch(c);
      std::printf("%10d %12.0f %12.2f %12.0f %12.2f %14.1f\n", budget, 100 * reach.successRate(), reach.medianTime,
                  100 * punch.successRate(), punch.medianTime, 0.5 * (reach.tickMsP50 + punch.tickMsP50));
      std::fflush(stdout);
      rows.push_back({{"evaluations", budget}, {"reach", toJson(reach, c)}, {"punch", toJson(punch, c)}});
    }
    writeJson(o->json, {{"sweep", rows}});
  });
}

}  // namespace sparring::bench
