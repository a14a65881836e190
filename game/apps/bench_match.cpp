#include "game/apps/bench_match.h"

#include <cstdio>
#include <memory>

#include "controllers/boxer_settings.h"
#include "game/ai_commander.h"
#include "game/apps/bench_common.h"
#include "game/local_match.h"
#include "game/match_rules.h"

namespace sparring::bench {

namespace {

struct MatchOptions {
  std::string scene = "scenes/ring.json", settings = "controllers/boxer.json", rules = "rules/match.json";
  int evaluations = 30, threads = 2, rounds = 1;
  double roundSeconds = 30, difficulty = 0.8;
  uint64_t seed = 1;
};

void runMatch(const MatchOptions& o) {
  const SceneDef scene = loadScene(assetPath(o.scene));
  ControllerSettings red = loadControllerSettings(assetPath(o.settings), scene.characters[0].def);
  red.evaluationsPerTick = o.evaluations;
  red.deadlineSeconds = 0;
  red.seed = o.seed;
  ControllerSettings blue = red;
  blue.seed = o.seed + 1;
  MatchRules rules = loadMatchRules(assetPath(o.rules));
  rules.rounds = o.rounds;
  rules.roundSeconds = o.roundSeconds;
  LocalMatch local(scene, red, blue, o.threads);
  Match match(rules);
  AiCommander ai[2] = {AiCommander(0, o.seed, o.difficulty), AiCommander(1, o.seed + 1, o.difficulty)};
  std::printf("AI vs AI: %s, %d evaluations per tick, %d threads, %d round(s) of %.0f s\n", optimizerName(red.optimizer),
              o.evaluations, o.threads, rules.rounds, rules.roundSeconds);
  std::printf("%6s %6s %8s %10s %10s %8s %8s %10s %12s\n", "sim s", "round", "left s", "red hp", "blue hp",
              "red hits", "blue hits", "evals/tick", "ms/tick p50");
  const double dt = local.tickSeconds();
  const int perSecond = static_cast<int>(std::lround(1.0 / dt));
  std::vector<double> ms;
  long evaluations = 0;
  for (long tick = 1; !match.over(); ++tick) {
    for (int b = 0; b < 2; ++b) local.setCommand(b, ai[b].decide(local.world(), dt));
    for (const Hit& h : local.tick()) match.onHit(h);
    match.advance(dt);
    for (int b = 0; b < 2; ++b) {
      ms.push_back(local.controller(b).stats().wallSeconds * 1e3);
      evaluations += local.controller(b).stats().evaluations;
    }
    if (tick % perSecond == 0 || match.over()) {
      std::printf("%6.1f %6d %8.1f %10.1f %10.1f %8d %8d %10.1f %12.1f\n", tick * dt, match.round(),
                  match.roundTimeLeft(), match.health(0), match.health(1), match.punchesLanded(0),
                  match.punchesLanded(1), double(evaluations) / ms.size(), median(ms));
      std::fflush(stdout);
      ms.clear();
      evaluations = 0;
    }
  }
  const char* names[2] = {"red", "blue"};
  if (match.winner() >= 0)
    std::printf("%s wins by %s\n", names[match.winner()], outcomeName(match.outcome()));
  else
    std::printf("draw\n");
}

}  // namespace

void addMatchCommand(CLI::App& app) {
  auto o = std::make_shared<MatchOptions>();
  auto* cmd = app.add_subcommand("match", "AI vs AI under the match rules, printing live stats each simulated second");
  cmd->add_option("--evaluations", o->evaluations, "Evaluations per tick per boxer")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--threads", o->threads, "Rollout threads per controller")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--rounds", o->rounds, "Rounds")->capture_default_str()->check(CLI::Range(1, 99));
  cmd->add_option("--round-seconds", o->roundSeconds, "Simulated seconds per round")->capture_default_str()->check(CLI::Range(5.0, 3600.0));
  cmd->add_option("--difficulty", o->difficulty, "AI difficulty, 0 to 1")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--seed", o->seed, "Seed")->capture_default_str();
  cmd->add_option("--rules", o->rules, "Match rules")->capture_default_str();
  cmd->callback([o] { runMatch(*o); });
}

}  // namespace sparring::bench
