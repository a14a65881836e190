// `sparring-bench commitment`: the plan commitment's Pareto. For each setting, what a
// networked player predicts and sees of its opponent (wan and bad, AI and drag
// commanders, in virtual time), against what the commitment costs in play at 1.0x
// (reach and punch success and time, and the duel's landed punches).
#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "bench/common.h"
#include "bench/net.h"
#include "bench/net_figures.h"
#include "cli/shared_options.h"
#include "game/content_options.h"
#include "game/net/correction_smoother.h"
#include "game/net/net_match_runner.h"
#include "game/scenarios.h"

namespace sparring::bench {
namespace {

struct SweepOptions {
  std::vector<std::string> settings{"off", "deviation"};
  std::vector<std::string> links{"wan", "bad"};
  std::vector<std::string> commanders{"ai", "drag"};
  int netSeeds = 5, controlSeeds = 2, trials = 20, jobs = 2, threads = 2, population = 8, evaluations = 8;
  double speed = 1.0, duelSeconds = 60;
  std::optional<int> budget;  // reach, punch and the duel at this many evaluations a tick instead of the speed's deadline
  bool net = true, control = true;
  ContentOptions content;
  std::string json;
};

// "MODE[:key=value,...]" over the settings file's commitment (keys: see --setting's help).
CommitmentOptions parseSetting(const std::string& spec, CommitmentOptions c) {
  const size_t colon = spec.find(':');
  c.mode = parseCommitmentMode(spec.substr(0, colon));
  if (colon == std::string::npos) return c;
  std::stringstream rest(spec.substr(colon + 1));
  for (std::string item; std::getline(rest, item, ',');) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos) throw CLI::ValidationError("--setting", "'" + item + "' in '" + spec + "' is not key=value");
    const std::string key = item.substr(0, eq);
    double v = 0;
    try {
      v = std::stod(item.substr(eq + 1));
    } catch (const std::exception&) {
      throw CLI::ValidationError("--setting", "'" + item + "' in '" + spec + "' has no number");
    }
    if (key == "ticks" && v >= 1 && v <= 60) c.ticks = static_cast<int>(v);
    else if (key == "weight" && v >= 0) c.weight = v;
    else if (key == "margin" && v >= 0 && v <= 1) c.margin = v;
    else if (key == "release" && v > 0 && v <= 2) c.releaseMeters = v;
    else if (key == "shape" && (v == 0 || v == 1)) c.shapeSearch = v == 1;
    else if (key == "link" && (v == 0 || v == 1)) c.followLink = v == 1;
    else if (key == "seed" && (v == 0 || v == 1)) c.reachSeed = v == 1;
    else if (key == "search" && v >= 0 && v <= 60) c.punchSearchTicks = static_cast<int>(v);
    else throw CLI::ValidationError("--setting", "'" + item + "' in '" + spec + "': keys are ticks (1-60), link (0 or 1: ticks from the link), weight (>= 0), margin (0-1), release (m), shape (0 or 1), seed (0 or 1: reach seeds), search (0-60: ticks a punch searches free)");
  }
  return c;
}

// One link and commander over the seeds: medians of every player's run.
struct NetFigures {
  double predictionMm = 0, seenMm = 0, corrections = 0;
  int landed = 0, failed = 0;
};

struct NetJob {
  std::string link;
  CommanderKind commander;
  uint64_t seed;
};

struct NetResult {
  double prediction[2], seen[2], corrections[2];
  int landed = 0;
  bool completed = false;
};

NetResult runOne(const SweepOptions& o, const CommitmentOptions& commitment, const NetJob& job) {
  NetMatchOptions s;
  s.files = o.content.files;
  s.assets = o.content.assets;
  s.link = net::linkProfile(job.link);
  s.transport = NetMatchOptions::Transport::Simulated;
  s.seed = job.seed;
  s.population = o.population;
  s.evaluations = o.evaluations;
  s.commander = job.commander;
  s.commitment = commitment;
  s.bots.recordPredictions = true;
  const NetMatchReport r = runNetMatch(s, [](const std::string&) {});
  NetResult out;
  out.completed = r.completed;
  if (!r.completed) return out;
  const std::vector<WorldState> truth = serverStates(s, r);
  const SceneDef scene = loadContent(s.files, s.assets).scene;
  for (int c = 0; c < 2; ++c) {
    const SeenFigures seen = whatThePlayerSees(r.players[c], truth, scene, c, 1.0 / r.rules.tickHz, kDefaultSmoothingSeconds);
    out.prediction[c] = medianMm(r.players[c].predictionError);
    out.seen[c] = medianMm(seen.errorMeters);
    out.corrections[c] = seen.correctionMetersPerSecond;
    out.landed += r.result.landed[c];
  }
  return out;
}

// Every (link, commander, seed) match of one setting, on `jobs` threads: each match is in
// virtual time, so the figures do not depend on how many run at once.
std::map<std::pair<std::string, CommanderKind>, NetFigures> netFigures(const SweepOptions& o, const CommitmentOptions& commitment) {
  std::vector<NetJob> jobs;
  for (const auto& link : o.links)
    for (const auto& name : o.commanders)
      for (int seed = 1; seed <= o.netSeeds; ++seed) jobs.push_back({link, commandersByName().at(name), uint64_t(seed)});
  std::vector<NetResult> results(jobs.size());
  std::mutex m;
  size_t next = 0;
  std::string error;
  auto worker = [&] {
    for (;;) {
      size_t i;
      {
        std::lock_guard lock(m);
        if (next >= jobs.size() || !error.empty()) return;
        i = next++;
      }
      try {
        results[i] = runOne(o, commitment, jobs[i]);
      } catch (const std::exception& e) {
        std::lock_guard lock(m);
        error = e.what();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, o.jobs); ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error("a networked match failed: " + error);
  std::map<std::pair<std::string, CommanderKind>, std::vector<size_t>> groups;
  for (size_t i = 0; i < jobs.size(); ++i) groups[{jobs[i].link, jobs[i].commander}].push_back(i);
  std::map<std::pair<std::string, CommanderKind>, NetFigures> out;
  for (const auto& [key, indices] : groups) {
    std::vector<double> pred, seen, corr;
    NetFigures& f = out[key];
    for (size_t i : indices) {
      if (!results[i].completed) {
        ++f.failed;
        continue;
      }
      for (int c = 0; c < 2; ++c)
        pred.push_back(results[i].prediction[c]), seen.push_back(results[i].seen[c]), corr.push_back(results[i].corrections[c]);
      f.landed += results[i].landed;
    }
    if (!pred.empty()) f.predictionMm = median(pred), f.seenMm = median(seen), f.corrections = median(corr);
  }
  return out;
}

struct ControlFigures {
  double reach = 0, reachSeconds = 0, punch = 0, punchSeconds = 0, duelLanded = 0;
};

// Over the control seeds: success over all trials, the median of the seeds' median times,
// and the duel's landed punches (both boxers) summed.
ControlFigures controlFigures(const SweepOptions& o, const CommitmentOptions& commitment) {
  ControlFigures f;
  std::vector<double> reachTimes, punchTimes;
  int reachHits = 0, reachTrials = 0, punchHits = 0, punchTrials = 0;
  for (int seed = 1; seed <= o.controlSeeds; ++seed) {
    ScenarioOptions c = scenarioConfig(o.content.load());
    c.settings.commitment = commitment;
    c.settings.seed = seed;
    c.seed = seed;
    c.speed = o.budget ? 0 : o.speed;
    if (o.budget) c.settings.evaluationsPerTick = *o.budget, c.settings.deadlineSeconds = 0;
    c.threads = o.threads;
    c.trials = o.trials;
    c.duelSeconds = o.duelSeconds;
    std::fprintf(stderr, "  control seed %d/%d: reach, punch%s\n", seed, o.controlSeeds, o.duelSeconds > 0 ? ", duel" : "");
    const ScenarioResult reach = runReach(c), punch = runPunch(c);
    reachHits += reach.successes, reachTrials += reach.trials, reachTimes.push_back(reach.medianTime);
    punchHits += punch.successes, punchTrials += punch.trials, punchTimes.push_back(punch.medianTime);
    if (o.duelSeconds > 0) {
      const ScenarioResult duel = runDuel(c);
      f.duelLanded += duel.extra.at("red_hits") + duel.extra.at("blue_hits");
    }
  }
  f.reach = reachTrials ? double(reachHits) / reachTrials : 0, f.reachSeconds = median(reachTimes);
  f.punch = punchTrials ? double(punchHits) / punchTrials : 0, f.punchSeconds = median(punchTimes);
  return f;
}

void runSweep(const SweepOptions& o) {
  const CommitmentOptions fromFile = o.content.load().controller.commitment;
  char pace[64];
  if (o.budget) std::snprintf(pace, sizeof pace, "%d evaluations a tick", *o.budget);
  else std::snprintf(pace, sizeof pace, "%.2fx", o.speed);
  std::printf("commitment sweep: netmatch over %d seeds (population %d, %d evaluations, virtual time); reach, punch and a %.0f s duel "
              "at %s over %d seeds (%d trials, %d threads)\n",
              o.netSeeds, o.population, o.evaluations, o.duelSeconds, pace, o.controlSeeds, o.trials, o.threads);
  std::printf("%-40s", "setting");
  if (o.net)
    for (const auto& link : o.links)
      for (const auto& name : o.commanders) std::printf(" %16s", (link + " " + name + " p/s/c").c_str());
  if (o.net) std::printf(" %7s", "landed");
  if (o.control) std::printf(" %7s %7s %7s %7s %6s", "reach%", "reach s", "punch%", "punch s", "duel");
  std::printf("\n");
  std::fflush(stdout);
  nlohmann::json rows = nlohmann::json::array();
  for (const std::string& spec : o.settings) {
    const CommitmentOptions c = parseSetting(spec, fromFile);
    nlohmann::json row = {{"setting", spec}, {"commitment", describeCommitment(c)}};
    std::printf("%-40s", spec.c_str());
    if (o.net) {
      int landed = 0;
      std::fprintf(stderr, "  %s: %zu networked matches\n", spec.c_str(), o.links.size() * o.commanders.size() * size_t(o.netSeeds));
      const auto figures = netFigures(o, c);
      for (const auto& link : o.links)
        for (const auto& name : o.commanders) {
          const NetFigures& f = figures.at({link, commandersByName().at(name)});
          char cell[64];
          std::snprintf(cell, sizeof cell, "%.0f/%.0f/%.2f%s", f.predictionMm, f.seenMm, f.corrections, f.failed ? "!" : "");
          std::printf(" %16s", cell);
          landed += f.landed;
          const std::string key = link + "_" + name;
          row[key] = {{"prediction_error_mm_p50", f.predictionMm}, {"seen_error_mm_p50", f.seenMm},
                      {"seen_corrections_m_per_s", f.corrections}, {"landed", f.landed}, {"failed_matches", f.failed}};
        }
      std::printf(" %7d", landed);
      row["net_landed"] = landed;
    }
    if (o.control) {
      const ControlFigures f = controlFigures(o, c);
      std::printf(" %7.0f %7.2f %7.0f %7.2f %6.0f", 100 * f.reach, f.reachSeconds, 100 * f.punch, f.punchSeconds, f.duelLanded);
      row["reach_success"] = f.reach, row["reach_median_s"] = f.reachSeconds;
      row["punch_success"] = f.punch, row["punch_median_s"] = f.punchSeconds;
      row["duel_landed"] = f.duelLanded;
    }
    std::printf("\n");
    std::fflush(stdout);
    rows.push_back(row);
    writeJson(o.json, {{"rows", rows}});  // after each setting, so a long sweep keeps what it has
  }
}

}  // namespace

void addCommitmentCommand(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  auto* cmd = app.add_subcommand("commitment",
                                 "The plan commitment's Pareto: prediction and seen error (netmatch, virtual time) against reach, "
                                 "punch and the duel at game speed, one row per setting");
  cmd->add_option("--setting", o->settings,
                  "Commitment settings, each MODE[:key=value,...] over the settings file's (modes off, deviation, margin, freeze; "
                  "keys ticks, link, weight, margin, release, shape, seed, search), e.g. margin:margin=0.2,shape=1,seed=1,ticks=12")
      ->capture_default_str();
  cmd->add_option("--link", o->links, "Link profiles of the networked matches")->capture_default_str();
  cmd->add_option("--commander", o->commanders, "Commanders of the networked matches (ai, drag)")
      ->capture_default_str()->check(CLI::IsMember({"ai", "drag"}));
  cmd->add_option("--net-seeds", o->netSeeds, "Networked matches per link and commander (seeds 1..N)")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--control-seeds", o->controlSeeds, "Seeds of reach, punch and the duel (1..N)")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--trials", o->trials, "Reach and punch trials per seed")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--duel-seconds", o->duelSeconds, "Simulated seconds of each duel (0: none)")
      ->capture_default_str()->check(CLI::Range(0.0, 36000.0));
  cmd->add_option("--speed", o->speed, "Game speed of reach, punch and the duel (deadlines from the wall time a tick gets)")
      ->capture_default_str()->check(CLI::Range(0.01, 10.0));
  cmd->add_option_function<int>("--budget", [o](int v) { o->budget = v; },
                                "Reach, punch and the duel at this many evaluations a tick (deterministic) instead of --speed's deadline")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--population", o->population, "Bots' CMA-ES population in the networked matches")
      ->capture_default_str()->check(CLI::Range(4, 4096));
  cmd->add_option("--evaluations", o->evaluations, "Bots' evaluations per tick in the networked matches")
      ->capture_default_str()->check(CLI::Range(1, 10000));
  cmd->add_option("--jobs", o->jobs, "Networked matches at once (virtual time: the figures do not depend on it)")
      ->capture_default_str()->check(CLI::Range(1, 64));
  cli::addThreads(*cmd, o->threads, "Rollout threads of reach, punch and the duel");
  cmd->add_flag("!--no-net", o->net, "Skip the networked matches");
  cmd->add_flag("!--no-control", o->control, "Skip reach, punch and the duel");
  addContentOptions(*cmd, o->content);
  cmd->add_option("--json", o->json, "Also write the rows to this JSON file");
  cmd->callback([o] {
    const CommitmentOptions base = o->content.load().controller.commitment;
    for (const auto& s : o->settings) parseSetting(s, base);  // refuse a bad setting before hours of work
    for (const auto& l : o->links) net::linkProfile(l);
    runSweep(*o);
  });
}

}  // namespace sparring::bench
