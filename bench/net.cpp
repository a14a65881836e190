#include "bench/net.h"

#include "cli/shared_options.h"
#include "game/commitment_flags.h"
#include "game/content_options.h"
#include "game/replay.h"

#include <cstdio>
#include <memory>
#include <thread>

#include "controllers/boxer_settings.h"
#include "game/ai_commander.h"
#include "bench/common.h"
#include "game/offline_match.h"
#include "net/state_codec.h"
#include "game/net/correction_smoother.h"
#include "game/net/net_match_runner.h"
#include "bench/net_figures.h"

namespace sparring::bench {
namespace {

struct NetOptions {
  std::vector<std::string> links{"perfect", "wan", "bad", "stress"};
  NetMatchOptions setup;
  bool verbose = false;
  std::string json;
  double smoothing = kDefaultSmoothingSeconds;  // of what the player sees
  CommitmentFlags commitment;
};

// How well the model guessed the opponent's first unplanned action: the share guessed
// exactly (as the wire carries it), and the median worst joint's miss in degrees.
struct GuessFigures {
  double exactShare = 0, medianDegrees = 0;
};

GuessFigures guessFigures(const NetPlayerStats& p, const std::map<uint32_t, std::vector<double>>& sent) {
  std::vector<double> misses;
  int exact = 0;
  for (const auto& [tick, guess] : p.opponentGuesses) {
    auto it = sent.find(tick);
    if (it == sent.end() || it->second.size() != guess.size()) continue;
    double worst = 0;
    for (size_t d = 0; d < guess.size(); ++d) worst = std::max(worst, std::abs(guess[d] - it->second[d]));
    misses.push_back(worst * 180 / M_PI);
    exact += worst < 1e-9;
  }
  GuessFigures g;
  if (!misses.empty()) g.exactShare = double(exact) / misses.size(), g.medianDegrees = median(misses);
  return g;
}

double kbits(uint64_t bytes, double seconds) { return seconds > 0 ? bytes * 8.0 / 1000.0 / seconds : 0; }

void runNetMatches(const NetOptions& o) {
  nlohmann::json out = nlohmann::json::array();
  const CommitmentOptions commitment = o.setup.commitment ? *o.setup.commitment : loadContent(o.setup.files, o.setup.assets).controller.commitment;
  std::printf("opponent model: %s; commander: %s; commitment: %s\n", opponentPredictionName(o.setup.bots.opponentPrediction),
              commanderName(o.setup.commander), describeCommitment(commitment).c_str());
  std::printf("%-8s %5s %-22s %6s %8s %9s %9s %8s %8s %8s %8s %7s %7s %8s %8s %8s %5s %6s %8s\n", "link", "done", "result", "ticks",
              "missing", "down kb/s", "up kb/s", "snap B", "srv us", "lat ms", "pred mm", "own mm", "opp mm", "pred ms", "seen mm",
              "corr m/s", "hits", "lead", "diverge");
  for (const std::string& name : o.links) {
    NetMatchOptions s = o.setup;
    s.link = net::linkProfile(name);
    LogSink log = o.verbose ? stderrLog("netmatch") : LogSink([](const std::string&) {});
    const NetMatchReport r = runNetMatch(s, log);
    const double playSeconds = r.result.ticks / double(r.rules.tickHz) / s.speed;
    std::vector<double> cpu = r.server.tickCpuSeconds;
    const std::vector<WorldState> truth = r.completed ? serverStates(s, r) : std::vector<WorldState>{};
    const SceneDef scene = loadContent(s.files, s.assets).scene;
    for (int c = 0; c < 2; ++c) {
      const auto& p = r.players[c];
      char result[64];
      if (!r.completed) std::snprintf(result, sizeof result, "FAILED");
      else if (r.result.winner < 0) std::snprintf(result, sizeof result, "draw %.0f:%.0f", r.result.health[0], r.result.health[1]);
      else std::snprintf(result, sizeof result, "%s wins %.0f:%.0f", r.result.winner == 0 ? "red" : "blue", r.result.health[0], r.result.health[1]);
      const SeenFigures seen = whatThePlayerSees(p, truth, scene, c, 1.0 / r.rules.tickHz, o.smoothing);
      const GuessFigures guesses = guessFigures(p, r.sent[1 - c]);
      std::printf("%-8s %5s %-22s %6u %8ld %9.1f %9.1f %8.0f %8.0f %8.1f %8.2f %7.1f %7.1f %8.2f %8.1f %8.2f %5d %6d %8ld\n", c == 0 ? name.c_str() : "",
                  r.completed ? "yes" : "no", c == 0 ? result : (c == 1 ? "(blue)" : ""), r.result.ticks,
                  r.server.missingInputs[c], kbits(r.bytesReceived[c], r.wallSeconds), kbits(r.bytesSent[c], r.wallSeconds),
                  r.server.snapshotsSent ? double(r.server.snapshotBytes) / r.server.snapshotsSent : 0.0,
                  cpu.empty() ? 0.0 : median(cpu) * 1e6, p.inputLatency.empty() ? 0.0 : median(p.inputLatency) * 1e3,
                  medianMm(p.predictionError), medianMm(p.ownError), medianMm(p.opponentError),
                  p.predictSeconds.empty() ? 0.0 : median(p.predictSeconds) * 1e3, medianMm(seen.errorMeters),
                  seen.correctionMetersPerSecond, r.result.landed[c], r.lead[c], p.divergences);
      out.push_back({{"link", name}, {"player", c}, {"completed", r.completed}, {"failure", r.failure},
                     {"ticks", r.result.ticks}, {"winner", r.result.winner}, {"missing_inputs", r.server.missingInputs[c]},
                     {"down_kbit_s", kbits(r.bytesReceived[c], r.wallSeconds)}, {"up_kbit_s", kbits(r.bytesSent[c], r.wallSeconds)},
                     {"snapshot_bytes", r.server.snapshotsSent ? double(r.server.snapshotBytes) / r.server.snapshotsSent : 0.0},
                     {"server_cpu_us_p50", cpu.empty() ? 0.0 : median(cpu) * 1e6},
                     {"server_cpu_us_p99", cpu.empty() ? 0.0 : percentile(cpu, 0.99) * 1e6},
                     {"input_latency_ms_p50", p.inputLatency.empty() ? 0.0 : median(p.inputLatency) * 1e3},
                     {"input_latency_ms_p90", p.inputLatency.empty() ? 0.0 : percentile(p.inputLatency, 0.9) * 1e3},
                     {"prediction_error_mm_p50", p.predictionError.empty() ? 0.0 : median(p.predictionError) * 1e3},
                     {"prediction_error_mm_p90", p.predictionError.empty() ? 0.0 : percentile(p.predictionError, 0.9) * 1e3},
                     {"own_error_mm_p50", medianMm(p.ownError)}, {"opponent_error_mm_p50", medianMm(p.opponentError)},
                     {"opponent_error_mm_p90", p.opponentError.empty() ? 0.0 : percentile(p.opponentError, 0.9) * 1e3},
                     {"predict_ms_p50", p.predictSeconds.empty() ? 0.0 : median(p.predictSeconds) * 1e3},
                     {"predict_ms_p90", p.predictSeconds.empty() ? 0.0 : percentile(p.predictSeconds, 0.9) * 1e3},
                     {"guess_exact_share", guesses.exactShare}, {"guess_error_deg_p50", guesses.medianDegrees},
                     {"seen_error_mm_p50", medianMm(seen.errorMeters)},
                     {"seen_error_mm_p90", seen.errorMeters.empty() ? 0.0 : percentile(seen.errorMeters, 0.9) * 1e3},
                     {"seen_corrections_m_per_s", seen.correctionMetersPerSecond}, {"smoothing_s", o.smoothing},
                     {"opponent_model", opponentPredictionName(s.bots.opponentPrediction)}, {"landed", r.result.landed[c]},
                     {"commander", commanderName(s.commander)}, {"commitment", describeCommitment(commitment)},
                     {"commit_ticks", p.commitTicks},
                     {"rtt_ms", r.roundTripMs[c]}, {"lead", r.lead[c]}, {"divergences", p.divergences},
                     {"skipped_ticks", p.skippedTicks}, {"reconnects", p.reconnects},
                     {"plan_ms_p50", p.planSeconds.empty() ? 0.0 : median(p.planSeconds) * 1e3}, {"stale_snapshots", p.stale}, {"play_seconds", playSeconds}});
    }
    std::printf("%-8s server: cpu/tick p50 %.0f us p99 %.0f us; inputs stale %ld dup %ld conflicting %ld; link dropped %ld dup %ld; reconnects %ld; %s\n",
                "", cpu.empty() ? 0.0 : median(cpu) * 1e6, cpu.empty() ? 0.0 : percentile(cpu, 0.99) * 1e6,
                r.server.inputsStale, r.server.inputsDuplicate, r.server.inputsConflicting, r.link.dropped,
                r.link.duplicated, r.players[0].reconnects + r.players[1].reconnects, r.completed ? "completed" : r.failure.c_str());
    std::fflush(stdout);
  }
  writeJson(o.json, out);
}

struct SnapshotOptions {
  int ticks = 300, evaluations = 8;
  uint64_t seed = 1;
  std::string json;
};

// What quantized snapshots cost and change, on the states of a real AI-vs-AI match.
void runSnapshotFigures(const SnapshotOptions& o) {
  const Content content = loadContent();
  const ControllerOptions cs = withEvaluationBudget(content.controller, o.evaluations, o.seed);
  const ControllerOptions blue = withEvaluationBudget(cs, o.evaluations, o.seed + 1);
  OfflineMatch local(content.scene, content.rules, cs, blue, 1);
  AiCommander ai[2] = {AiCommander(0, o.seed, 0.8), AiCommander(1, o.seed + 1, 0.8)};
  const net::Shape shape = MatchCore::shapeOf(local.world());
  std::vector<double> bytes, pos, ori, vel, angvel, encodeUs, decodeUs, drift;
  for (int t = 0; t < o.ticks; ++t) {
    for (int b = 0; b < 2; ++b) local.setCommand(b, ai[b].decide(local.world(), local.tickSeconds()));
    local.tick();
    const WorldState exact = local.world().capture();
    net::Snapshot snap;
    snap.tick = t;
    for (int b = 0; b < 2; ++b) snap.plans[b] = planToWire(local.controller(b).plan(), t);
    snap.state = exact;
    auto t0 = Clock::now();
    const std::vector<uint8_t> wire = net::encode(snap, shape);
    encodeUs.push_back(secondsSince(t0) * 1e6);
    t0 = Clock::now();
    auto decoded = net::decode(wire, shape);
    decodeUs.push_back(secondsSince(t0) * 1e6);
    if (!decoded) throw std::runtime_error("a snapshot failed to decode");
    bytes.push_back(static_cast<double>(wire.size()));
    const net::StateError e = net::stateError(exact, std::get<net::Snapshot>(*decoded).state);
    pos.push_back(e.position), ori.push_back(e.orientation), vel.push_back(e.linearVelocity), angvel.push_back(e.angularVelocity);
    // How far one quantization moves the trajectory: 1 s on from the exact and the
    // quantized state, the same targets held.
    if (t % 30 == 29) {
      auto a = local.world().clone();
      auto b = local.world().clone();
      b->restore(net::quantizeState(exact, shape).value());
      for (int s = 0; s < 60; ++s) a->step(), b->step();
      drift.push_back(net::stateError(a->capture(), b->capture()).position);
    }
  }
  std::printf("snapshots of %d ticks of an AI-vs-AI match (medians; max in brackets)\n", o.ticks);
  auto maxOf = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
  std::printf("  size                 %.0f bytes (%.0f), budget %zu, exact doubles would be %d\n", median(bytes), maxOf(bytes),
              net::kSnapshotBudgetBytes, shape.bodies * 13 * 8 + shape.totalDofs() * 8);
  std::printf("  encode / decode      %.1f / %.1f us\n", median(encodeUs), median(decodeUs));
  std::printf("  quantization error   position %.2e m (%.2e), orientation %.2e rad (%.2e)\n", median(pos), maxOf(pos),
              median(ori), maxOf(ori));
  std::printf("                       velocity %.2e m/s (%.2e), angular %.2e rad/s (%.2e)\n", median(vel), maxOf(vel),
              median(angvel), maxOf(angvel));
  std::printf("  trajectory drift 1 s after one quantization: %.2e m (%.2e) over %zu samples\n", median(drift),
              maxOf(drift), drift.size());
  std::printf("  the server continues from the quantized state, so a client's resync error is 0 (bit-exact)\n");
  writeJson(o.json, {{"bytes_p50", median(bytes)}, {"bytes_max", maxOf(bytes)}, {"encode_us", median(encodeUs)},
                     {"decode_us", median(decodeUs)}, {"position_error_m", median(pos)}, {"position_error_max_m", maxOf(pos)},
                     {"orientation_error_rad", median(ori)}, {"velocity_error", median(vel)},
                     {"angular_velocity_error", median(angvel)}, {"drift_1s_m", median(drift)}, {"drift_1s_max_m", maxOf(drift)}});
}

}  // namespace

void addNetCommands(CLI::App& app) {
  auto ro = std::make_shared<std::pair<std::string, ContentOptions>>();
  auto* rep = app.add_subcommand("replay", "Check a replay file: re-simulate every tick and compare every checksum and keyframe");
  rep->add_option("--verify", ro->first, "The replay (sparring-server --replays DIR writes them)")->required();
  addContentOptions(*rep, ro->second);
  rep->callback([ro] {
    const Replay r = loadReplay(ro->first);
    const Content content = ro->second.load();
    std::printf("%s: Sparring %s, %zu ticks (%.1f s), %zu keyframes, %s; final health %.1f : %.1f%s\n", ro->first.c_str(),
                r.gameVersion.c_str(), r.ticks.size(), r.ticks.size() / static_cast<double>(content.rules.tickHz), r.keyframes.size(),
                r.quantized ? "quantized (a server's)" : "exact", r.final.health[0], r.final.health[1], r.forfeit ? " (forfeit)" : "");
    std::printf("opens in round %d with %.3f s left, health %.1f : %.1f\n", r.openingScore.round, r.openingScore.roundTimeLeft,
                r.openingScore.health[0], r.openingScore.health[1]);
    const ReplayVerification v = verifyReplay(r, content);
    if (!v.ok()) throw ReplayError(ro->first + ": " + v.problem);
    std::printf("verified: all %u ticks and %d keyframes re-simulate bit for bit\n", v.ticksChecked, v.keyframesChecked);
  });

  auto so = std::make_shared<SnapshotOptions>();
  auto* snap = app.add_subcommand("snapshot", "Snapshot size, codec cost and quantization (resync) error on a real match");
  snap->add_option("--ticks", so->ticks, "Ticks of AI-vs-AI play to sample")->capture_default_str()->check(CLI::Range(30, 100000));
  snap->add_option("--evaluations", so->evaluations, "Evaluations per tick per boxer")->capture_default_str()->check(CLI::Range(1, 10000));
  cli::addSeed(*snap, so->seed, "Seed");
  snap->add_option("--json", so->json, "Also write the figures to this JSON file");
  snap->callback([so] { runSnapshotFigures(*so); });

  auto o = std::make_shared<NetOptions>();
  auto* cmd = app.add_subcommand("netmatch", "A server and two AI bots in one process over loopback UDP, through a simulated link");
  cmd->add_option("--link", o->links, "Link profiles (one-way delays): perfect, rtt100 (50 ms), wan (100+-20 ms, 1% loss), bad (250+-100 ms, 5% loss, 10% dup), stress (100+-20 ms, 25% loss, 25% dup)")
      ->capture_default_str();
  cli::addSeed(*cmd, o->setup.seed, "Seed (bots' controllers, AI and the link)");
  cmd->add_option("--evaluations", o->setup.evaluations, "Evaluations per tick per bot")->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->add_option("--speed", o->setup.speed, "Game speed")->capture_default_str()->check(CLI::Range(0.05, 4.0));
  cmd->add_option("--population", o->setup.population, "Bots' CMA-ES population (a tick runs at least one generation)")->check(CLI::Range(4, 4096));
  NetPlayerOptions& bots = o->setup.bots;
  bots.recordPredictions = true;  // for what the player sees
  cmd->add_option("--opponent-model", bots.opponentPrediction,
                  "How the bots predict the opponent's targets up to the tick they plan: hold (its current targets), "
                  "plan (hold until its newest plan starts, then follow it), plans (each tick the newest plan made by then)")
      ->transform(CLI::CheckedTransformer(opponentPredictionsByName()))
      ->default_str(opponentPredictionName(bots.opponentPrediction));
  cmd->add_option("--opponent-plan-ticks", bots.opponentPlanTicks,
                  "With plan or plans: follow a plan this many ticks past its start, then hold (0: its whole horizon)")
      ->capture_default_str()->check(CLI::Range(0, 1000));
  cmd->add_option("--input-delay", o->setup.inputDelayTicks, "The server's input delay (ticks clients keep their inputs ahead by)")
      ->capture_default_str()->check(CLI::Range(1, 30));
  cmd->add_option("--opponent-plan-seconds", o->setup.opponentPlanSeconds,
                  "How long the bots' rollouts follow the opponent's plan before it holds its pose (default: the settings' opponent_plan_s)")
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--round-seconds", o->setup.roundSeconds, "Simulated seconds per round")->capture_default_str()->check(CLI::Range(5.0, 3600.0));
  cmd->add_option("--rounds", o->setup.rounds, "Rounds")->capture_default_str()->check(CLI::Range(1, 99));
  cmd->add_option("--transport", o->setup.transport,
                  "udp: real ENet on loopback in wall time; simulated: the in-process link in virtual time "
                  "(deterministic; bandwidth and latency figures are then of virtual time)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, NetMatchOptions::Transport>{
          {"udp", NetMatchOptions::Transport::Udp}, {"simulated", NetMatchOptions::Transport::Simulated}}))
      ->capture_default_str();
  cli::addAssets(*cmd, o->setup.assets);
  cmd->add_option("--smoothing", o->smoothing,
                  "Seconds of the correction smoothing through which 'seen' draws each prediction, as the client does (0: none)")
      ->capture_default_str()->check(CLI::Range(0.0, 2.0));
  cmd->add_option("--commander", o->setup.commander,
                  "Who commands the bots' boxers: ai (the sparring partner, commands that jump now and then) or drag "
                  "(a person's mouse: smooth drags, jabs thrown as flicks)")
      ->transform(CLI::CheckedTransformer(commandersByName()))
      ->default_str(commanderName(o->setup.commander));
  addCommitmentFlags(*cmd, o->commitment);
  cmd->add_flag("--verbose", o->verbose, "Print the server's and bots' logs");
  cmd->add_option("--json", o->json, "Also write the figures to this JSON file");
  cmd->callback([o] {
    for (const auto& l : o->links) net::linkProfile(l);  // refuse unknown names before anything runs
    if (o->commitment.any()) o->setup.commitment = o->commitment.over(loadContent(o->setup.files, o->setup.assets).controller.commitment);
    runNetMatches(*o);
  });
}

}  // namespace sparring::bench
