#include "game/apps/bench_net.h"

#include <cstdio>
#include <memory>

#include "game/apps/bench_common.h"
#include "game/net/net_match_runner.h"

namespace sparring::bench {
namespace {

struct NetOptions {
  std::vector<std::string> links{"perfect", "wan", "bad", "stress"};
  NetMatchSetup setup;
  bool verbose = false;
  std::string json;
};

double kbits(uint64_t bytes, double seconds) { return seconds > 0 ? bytes * 8.0 / 1000.0 / seconds : 0; }

void runNetMatches(const NetOptions& o) {
  nlohmann::json out = nlohmann::json::array();
  std::printf("%-8s %5s %-22s %6s %8s %9s %9s %8s %8s %8s %8s %6s %8s\n", "link", "done", "result", "ticks",
              "missing", "down kb/s", "up kb/s", "snap B", "srv us", "lat ms", "pred mm", "lead", "diverge");
  for (const std::string& name : o.links) {
    NetMatchSetup s = o.setup;
    s.link = net::linkProfile(name);
    LogSink log = o.verbose ? stderrLog("netmatch") : LogSink([](const std::string&) {});
    const NetMatchReport r = runNetMatch(s, log);
    const double playSeconds = r.result.ticks / 30.0 / s.speed;
    std::vector<double> cpu = r.server.tickCpuSeconds;
    for (int c = 0; c < 2; ++c) {
      const auto& p = r.players[c];
      char result[64];
      if (!r.completed) std::snprintf(result, sizeof result, "FAILED");
      else if (r.result.winner < 0) std::snprintf(result, sizeof result, "draw %.0f:%.0f", r.result.health[0], r.result.health[1]);
      else std::snprintf(result, sizeof result, "%s wins %.0f:%.0f", r.result.winner == 0 ? "red" : "blue", r.result.health[0], r.result.health[1]);
      std::printf("%-8s %5s %-22s %6u %8ld %9.1f %9.1f %8.0f %8.0f %8.1f %8.2f %6d %8ld\n", c == 0 ? name.c_str() : "",
                  r.completed ? "yes" : "no", c == 0 ? result : (c == 1 ? "(blue)" : ""), r.result.ticks,
                  r.server.missingInputs[c], kbits(r.bytesReceived[c], r.wallSeconds), kbits(r.bytesSent[c], r.wallSeconds),
                  r.server.snapshotsSent ? double(r.server.snapshotBytes) / r.server.snapshotsSent : 0.0,
                  cpu.empty() ? 0.0 : median(cpu) * 1e6, p.inputLatency.empty() ? 0.0 : median(p.inputLatency) * 1e3,
                  p.predictionError.empty() ? 0.0 : median(p.predictionError) * 1e3, r.lead[c], p.divergences);
      out.push_back({{"link", name}, {"player", c}, {"completed", r.completed}, {"failure", r.failure},
                     {"ticks", r.result.ticks}, {"winner", r.result.winner}, {"missing_inputs", r.server.missingInputs[c]},
                     {"down_kbit_s", kbits(r.bytesReceived[c], r.wallSeconds)}, {"up_kbit_s", kbits(r.bytesSent[c], r.wallSeconds)},
                     {"snapshot_bytes", r.server.snapshotsSent ? double(r.server.snapshotBytes) / r.server.snapshotsSent : 0.0},
                     {"server_cpu_us_p50", cpu.empty() ? 0.0 : median(cpu) * 1e6},
                     {"server_cpu_us_p99", cpu.empty() ? 0.0 : percentile(cpu, 0.99) * 1e6},
                     {"input_latency_ms_p50", p.inputLatency.empty() ? 0.0 : median(p.inputLatency) * 1e3},
                     {"input_latency_ms_p90", p.inputLatency.empty() ? 0.0 : percentile(p.inputLatency, 0.9) * 1e3},
                     {"prediction_error_mm_p50", p.predictionError.empty() ? 0.0 : median(p.predictionError) * 1e3},
                     {"rtt_ms", r.roundTripMs[c]}, {"lead", r.lead[c]}, {"divergences", p.divergences},
                     {"skipped_ticks", p.skippedTicks}, {"stale_snapshots", p.stale}, {"play_seconds", playSeconds}});
    }
    std::printf("%-8s server: cpu/tick p50 %.0f us p99 %.0f us; inputs stale %ld dup %ld conflicting %ld; link dropped %ld dup %ld; %s\n",
                "", cpu.empty() ? 0.0 : median(cpu) * 1e6, cpu.empty() ? 0.0 : percentile(cpu, 0.99) * 1e6,
                r.server.inputsStale, r.server.inputsDuplicate, r.server.inputsConflicting, r.link.dropped,
                r.link.duplicated, r.completed ? "completed" : r.failure.c_str());
    std::fflush(stdout);
  }
  writeJson(o.json, out);
}

}  // namespace

void addNetCommands(CLI::App& app) {
  auto o = std::make_shared<NetOptions>();
  auto* cmd = app.add_subcommand("netmatch", "A server and two AI bots in one process over loopback UDP, through a simulated link");
  cmd->add_option("--link", o->links, "Link profiles: perfect, wan (100+-20 ms, 1% loss), bad (250+-100 ms, 5% loss, 10% dup), stress (25% loss, 25% dup)")
      ->capture_default_str();
  cmd->add_option("--seed", o->setup.seed, "Seed (bots' controllers, AI and the link)")->capture_default_str();
  cmd->add_option("--evaluations", o->setup.evaluations, "Evaluations per tick per bot")->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->add_option("--speed", o->setup.speed, "Game speed")->capture_default_str()->check(CLI::Range(0.05, 4.0));
  cmd->add_option("--round-seconds", o->setup.roundSeconds, "Simulated seconds per round")->capture_default_str()->check(CLI::Range(5.0, 3600.0));
  cmd->add_option("--rounds", o->setup.rounds, "Rounds")->capture_default_str()->check(CLI::Range(1, 99));
  cmd->add_flag("--verbose", o->verbose, "Print the server's and bots' logs");
  cmd->add_option("--json", o->json, "Also write the figures to this JSON file");
  cmd->callback([o] {
    for (const auto& l : o->links) net::linkProfile(l);  // refuse unknown names before anything runs
    runNetMatches(*o);
  });
}

}  // namespace sparring::bench
