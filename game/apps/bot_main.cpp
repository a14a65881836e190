// sparring-bot: a headless AI boxer. With --connect it joins a server as a player (or
// spectator) and plays until its matches end; with --local it plays an AI-vs-AI match
// in this process under the match rules, printing live stats each simulated second.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#include "game/ai_commander.h"
#include "cli/cli_main.h"
#include "game/content_options.h"
#include "game/offline_match.h"
#include "game/net/net_player.h"
#include "net/join_password.h"
#include "game/stats.h"
#include "game/name_flag.h"

namespace sparring {
namespace {

struct BotOptions {
  ContentOptions content;
  std::string server, name = "bot", passwordFile;
  bool joinOpen = false;
  bool local = false, spectate = false;
  int evaluations = 30, matches = 1, threads = 1, rounds = 0;
  double difficulty = 0.8, connectSeconds = 10, roundSeconds = 0;
  uint64_t seed = 1;
};

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void playOnServer(const BotOptions& o) {
  Content content = o.content.load();
  content.controller = withEvaluationBudget(content.controller, o.evaluations, o.seed);
  NetPlayerOptions po;
  po.name = o.name;
  po.role = o.spectate ? net::Role::Spectator : net::Role::Player;
  po.threads = o.threads;
  po.connectSeconds = o.connectSeconds;
  if (!o.passwordFile.empty()) po.password = net::readPasswordFile(o.passwordFile);
  po.joinOpen = o.joinOpen;
  NetPlayer player(content, po, stderrLog(o.name));
  std::unique_ptr<AiCommander> ai;
  const auto start = std::chrono::steady_clock::now();
  player.connect(o.server, 0);
  int played = 0;
  bool wasOver = false;
  while (true) {
    player.update(secondsSince(start));
    if (!ai && player.slot() >= 0) {
      ai = std::make_unique<AiCommander>(player.slot(), o.seed + 7, o.difficulty);
      player.setCommandSource([a = ai.get()](const World& w, int, double dt) { return a->decide(w, dt); });
    }
    const bool over = player.matchOver().has_value();
    if (over && !wasOver && ++played >= o.matches) break;
    wasOver = over;
    if (player.status() == NetPlayer::Status::Refused) throw std::runtime_error("refused: " + player.refusalText());
    if (player.status() == NetPlayer::Status::Disconnected)
      throw std::runtime_error(player.failure().empty() ? "disconnected from " + o.server : player.failure());
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  player.disconnect();
}

void playLocally(const BotOptions& o) {
  Content content = o.content.load();
  if (o.rounds) content.rules.rounds = o.rounds;
  if (o.roundSeconds > 0) content.rules.roundSeconds = o.roundSeconds;
  const ControllerOptions red = withEvaluationBudget(content.controller, o.evaluations, o.seed);
  const ControllerOptions blue = withEvaluationBudget(content.controller, o.evaluations, o.seed + 1);
  const MatchRules& rules = content.rules;
  OfflineMatch local(content.scene, rules, red, blue, o.threads);
  AiCommander ai[2] = {AiCommander(0, o.seed, o.difficulty), AiCommander(1, o.seed + 1, o.difficulty)};
  std::printf("AI vs AI: %s, %d evaluations per tick, %d threads, %d round(s) of %.0f s\n", optimizerName(red.optimizer),
              o.evaluations, o.threads, rules.rounds, rules.roundSeconds);
  std::printf("%6s %6s %8s %10s %10s %8s %8s %10s %12s\n", "sim s", "round", "left s", "red hp", "blue hp",
              "red hits", "blue hits", "evals/tick", "ms/tick p50");
  const double dt = local.tickSeconds();
  const Referee& referee = local.referee();
  std::vector<double> ms;
  long evaluations = 0;
  for (long tick = 1; !referee.over(); ++tick) {
    for (int b = 0; b < 2; ++b) local.setCommand(b, ai[b].decide(local.world(), dt));
    local.tick();
    for (int b = 0; b < 2; ++b) {
      ms.push_back(local.controller(b).stats().wallSeconds * 1e3);
      evaluations += local.controller(b).stats().evaluations;
    }
    if (tick % rules.tickHz == 0 || referee.over()) {
      std::printf("%6.1f %6d %8.1f %10.1f %10.1f %8d %8d %10.1f %12.1f\n", tick * dt, referee.round(),
                  referee.roundTimeLeft(), referee.health(0), referee.health(1), referee.punchesLanded(0),
                  referee.punchesLanded(1), double(evaluations) / ms.size(), median(ms));
      std::fflush(stdout);
      ms.clear();
      evaluations = 0;
    }
  }
  const char* names[2] = {"red", "blue"};
  if (referee.winner() >= 0) std::printf("%s wins by %s\n", names[referee.winner()], outcomeName(referee.outcome()));
  else std::printf("draw\n");
}

}  // namespace
}  // namespace sparring

int main(int argc, char** argv) {
  using namespace sparring;
  CLI::App app{"sparring-bot: a headless AI boxer. --connect HOST[:PORT] plays on a server; --local plays an "
               "AI-vs-AI match in this process"};
  BotOptions o;
  auto* connect = app.add_option("--connect", o.server, "Join the server at host[:port] as an AI player");
  auto* local = app.add_flag("--local", o.local, "AI vs AI in this process under the match rules, with live stats");
  connect->excludes(local);
  app.add_option("--name", o.name, "Player name")->capture_default_str()->check(wireNameCheck());
  app.add_option("--password-file", o.passwordFile, "With --connect: a private server's password (this file's first line)")
      ->check(CLI::ExistingFile);
  app.add_flag("--join-open", o.joinOpen, "With --password-file: still join a server that asks for no password");
  app.add_flag("--spectate", o.spectate, "With --connect: join as a spectator");
  app.add_option("--matches", o.matches, "With --connect: matches to play before leaving")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--connect-timeout", o.connectSeconds, "With --connect: seconds to keep trying to reach the server")
      ->capture_default_str()->check(CLI::Range(0.5, 3600.0));
  app.add_option("--evaluations", o.evaluations, "Evaluations per tick per boxer")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--threads", o.threads, "Rollout threads per controller")->capture_default_str()->check(CLI::Range(1, 64));
  app.add_option("--difficulty", o.difficulty, "AI difficulty, 0 to 1")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", o.seed, "Seed")->capture_default_str();
  app.add_option("--rounds", o.rounds, "With --local: override the rules' rounds")->check(CLI::Range(1, 99));
  app.add_option("--round-seconds", o.roundSeconds, "With --local: override the rules' round length (simulated s)")
      ->check(CLI::Range(5.0, 3600.0));
  addContentOptions(app, o.content);
  return runCommandLine(app, "sparring-bot", [&] {
    app.parse(argc, argv);
    if (o.server.empty() && !o.local) throw CLI::RequiredError("--connect HOST[:PORT] or --local");
    if (o.local) playLocally(o);
    else playOnServer(o);
  });
}
