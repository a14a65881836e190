#include "game/net/net_match_runner.h"

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "controllers/boxer_settings.h"
#include "game/ai_commander.h"

namespace sparring {
namespace {

// The setup's content with its rounds.
Content contentFor(const NetMatchOptions& setup) {
  Content content = loadContent(setup.files, setup.assets);
  content.rules.rounds = setup.rounds;
  content.rules.roundSeconds = setup.roundSeconds;
  return content;
}

// Everything of one networked match: the server, the link and the bots.
struct Rig {
  const NetMatchOptions& setup;
  const LogSink& log;
  Content content;
  std::unique_ptr<net::SimNetwork> network;  // Simulated only
  std::unique_ptr<MatchServer> server;
  std::unique_ptr<net::LinkProxy> proxy;
  net::HostPort serverAddress;
  std::unique_ptr<NetPlayer> bots[2];
  std::unique_ptr<Commander> commanders[2];

  Rig(const NetMatchOptions& s, const LogSink& l) : setup(s), log(l), content(contentFor(s)) {
    ServerOptions so;
    so.port = 0;
    so.gameSpeed = setup.speed;
    so.matches = 1;
    so.recordTicks = true;
    so.replayDir = setup.replayDir;
    so.inputDelayTicks = setup.inputDelayTicks;
    so.overDuration = 0.5;
    LogSink serverLog = [this](const std::string& line) { log("server: " + line); };
    if (simulated()) {
      network = std::make_unique<net::SimNetwork>(setup.link, setup.seed);
      server = std::make_unique<MatchServer>(content, so, serverLog, network->listen());
    } else {
      server = std::make_unique<MatchServer>(content, so, serverLog);
      serverAddress = {"127.0.0.1", server->port()};
      if (setup.link.name != "perfect") {
        proxy = std::make_unique<net::LinkProxy>(serverAddress, setup.link, setup.seed);
        serverAddress.port = proxy->port();
      }
    }
  }
  bool simulated() const { return setup.transport == NetMatchOptions::Transport::Simulated; }

  void pumpLink(double now) {
    if (proxy) proxy->pump(now * 1e3);
  }

  // The bots join one after the other, so that red and blue are assigned in order.
  bool join(const std::function<double()>& clock, const std::function<void()>& wait, std::string& failure) {
    for (int b = 0; b < 2; ++b) {
      Content mine = content;
      mine.controller = withEvaluationBudget(content.controller, setup.evaluations, setup.seed + b);
      if (setup.population > 0) mine.controller.population = setup.population;
      if (setup.opponentPlanSeconds >= 0) mine.controller.opponentPlanSeconds = setup.opponentPlanSeconds;
      if (setup.commitment) mine.controller.commitment = *setup.commitment;
      NetPlayerOptions po = setup.bots;
      po.name = b == 0 ? "bot-red" : "bot-blue";
      po.recordActions = true;
      bots[b] = std::make_unique<NetPlayer>(mine, po, [this, b](const std::string& l) {
        log(std::string(b == 0 ? "red bot: " : "blue bot: ") + l);
      });
      if (simulated()) bots[b]->connect(network->client(), clock());
      else bots[b]->connect(serverAddress.text(), clock());
      for (double until = clock() + 20; clock() < until && bots[b]->status() != NetPlayer::Status::Lobby;) {
        server->update(clock());
        pumpLink(clock());
        for (int j = 0; j <= b; ++j) bots[j]->update(clock());
        wait();
      }
      if (bots[b]->status() != NetPlayer::Status::Lobby) {
        failure = std::string("bot ") + po.name + " could not join (" + statusName(bots[b]->status()) + ")";
        return false;
      }
    }
    for (int b = 0; b < 2; ++b) {
      commanders[b] = makeCommander(setup.commander, bots[b]->slot(), setup.seed + 10 + b, setup.difficulty);
      Commander* commander = commanders[b].get();
      bots[b]->setCommandSource([commander](const World& w, int, double dt) { return commander->decide(w, dt); });
    }
    return true;
  }

  bool heard(int b) const { return bots[b]->matchOver().has_value(); }
  bool lost(int b) const {
    return bots[b]->status() == NetPlayer::Status::Disconnected || bots[b]->status() == NetPlayer::Status::Refused;
  }
  bool reconnecting(int b) const { return bots[b]->status() == NetPlayer::Status::Reconnecting; }
  bool matchRunning() const { return !server->finished() || server->phase() == net::Phase::Running; }
};

// Virtual time: one thread steps the clock by a millisecond and gives everyone a turn.
void playSimulated(Rig& rig, double& clock, std::string& failure) {
  const double dt = 1e-3;
  auto step = [&] {
    clock += dt;
    rig.server->update(clock);
    for (int b = 0; b < 2; ++b)
      if (!rig.heard(b) && !rig.lost(b)) rig.bots[b]->update(clock);
  };
  while (rig.matchRunning()) {
    if (clock > rig.setup.timeoutSeconds) {
      failure = "the match did not finish within " + std::to_string(rig.setup.timeoutSeconds) + " s";
      return;
    }
    if (rig.lost(0) || rig.lost(1)) {
      failure = "a bot lost its connection";
      return;
    }
    step();
  }
  for (double until = clock + 10; clock < until && !(rig.heard(0) && rig.heard(1));) step();
}

// Wall time: each bot plans on its own thread, as on its own machine; the server and
// the link run here. Each NetPlayer and the server own their ENet host, so nothing is shared.
void playOverUdp(Rig& rig, const std::function<double()>& clock, std::string& failure) {
  std::atomic<bool> stop{false};
  std::atomic<int> lost{0};
  // What the main thread may know of a bot while its thread runs.
  std::atomic<bool> heard[2] = {false, false}, reconnecting[2] = {false, false};
  std::vector<std::thread> threads;
  for (int i = 0; i < 2; ++i)
    threads.emplace_back([&, i] {
      while (!stop) {
        rig.bots[i]->update(clock());
        reconnecting[i] = rig.reconnecting(i);
        if (rig.heard(i)) {
          heard[i] = true;
          return;
        }
        if (rig.lost(i)) {
          ++lost;
          return;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(300));
      }
    });
  while (rig.matchRunning()) {
    const double now = clock();
    if (now > rig.setup.timeoutSeconds) {
      failure = "the match did not finish within " + std::to_string(rig.setup.timeoutSeconds) + " s";
      break;
    }
    if (lost) {
      failure = "a bot lost its connection";
      break;
    }
    rig.server->update(now);
    rig.pumpLink(now);
    if (rig.setup.everyLoop) rig.setup.everyLoop(now);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  // The bots hear the result (reliable, so through any loss).
  for (double until = clock() + 10; clock() < until && failure.empty();) {
    if (lost) break;
    if ((heard[0] || reconnecting[0]) && (heard[1] || reconnecting[1]) && clock() > until - 5) break;
    if (heard[0] && heard[1]) break;
    rig.server->update(clock());
    rig.pumpLink(clock());
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  stop = true;
  for (auto& t : threads) t.join();
}

}  // namespace

NetMatchReport runNetMatch(const NetMatchOptions& setup, const LogSink& log) {
  NetMatchReport report;
  Rig rig(setup, log);
  report.rules = rig.content.rules;
  const auto start = std::chrono::steady_clock::now();
  double virtualClock = 0;
  std::function<double()> clock = [&] {
    return rig.simulated() ? virtualClock : std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  std::function<void()> wait = [&] {
    if (rig.simulated()) virtualClock += 1e-3;
    else std::this_thread::sleep_for(std::chrono::microseconds(500));
  };
  if (!rig.join(clock, wait, report.failure)) return report;
  if (rig.simulated()) playSimulated(rig, virtualClock, report.failure);
  else playOverUdp(rig, clock, report.failure);

  // A bot still reconnecting (its link died on a very lossy profile) did not fail the
  // match; one that is connected must have heard the result.
  for (int i = 0; i < 2; ++i)
    if (report.failure.empty() && !rig.heard(i) && !rig.reconnecting(i))
      report.failure = "a bot never heard the match result";
  const MatchServer& server = *rig.server;
  report.wallSeconds = clock();
  report.completed = report.failure.empty() && !server.results().empty();
  if (!server.results().empty()) report.result = server.results().back();
  report.server = server.stats();
  report.applied = server.applied();
  report.replays = server.replaysWritten();
  if (rig.proxy) report.link = rig.proxy->stats();
  if (rig.network) report.link = rig.network->stats();
  for (int b = 0; b < 2; ++b) {
    const NetPlayer& bot = *rig.bots[b];
    const int c = bot.slot();
    if (c < 0) continue;
    report.players[c] = bot.stats();
    if (!bot.sentLog().empty()) report.sent[c] = bot.sentLog().back();
    if (bot.snapshot()) {
      report.lastSnapshotTick[c] = bot.snapshot()->tick;
      report.lastSnapshotChecksum[c] = bot.snapshot()->checksum;
    }
    report.bytesSent[c] = bot.bytesSent();
    report.bytesReceived[c] = bot.bytesReceived();
    report.lead[c] = bot.lead();
    report.roundTripMs[c] = bot.roundTripMs();
  }
  for (auto& b : rig.bots) b->disconnect();
  // Let the server see the goodbyes.
  for (int i = 0; i < 20; ++i) {
    wait();
    rig.server->update(clock());
    rig.pumpLink(clock());
    if (!rig.simulated()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return report;
}

MatchResult replayLocally(const NetMatchOptions& setup, const NetMatchReport& report) {
  const Content content = contentFor(setup);
  MatchCore sim(content.scene, report.rules, Quantization::On);
  std::vector<double> held[2];
  for (int c = 0; c < 2; ++c) {
    auto t = sim.world().targets(c);
    held[c].assign(t.begin(), t.end());
  }
  for (const AppliedTick& a : report.applied) {
    for (int c = 0; c < 2; ++c) {
      // Only whether the server had the action in time comes from the server.
      if (!a.own[c]) continue;
      auto it = report.sent[c].find(a.tick);
      if (it != report.sent[c].end()) held[c] = it->second;
    }
    sim.tick(held[0], held[1]);
    if (sim.referee().over()) break;
  }
  MatchResult r;
  r.outcome = sim.referee().outcome();
  r.winner = sim.referee().winner();
  for (int c = 0; c < 2; ++c) {
    r.health[c] = sim.referee().health(c);
    r.landed[c] = sim.referee().punchesLanded(c);
  }
  r.ticks = sim.tickCount();
  r.finalChecksum = sim.checksum();
  return r;
}

std::vector<WorldState> serverStates(const NetMatchOptions& setup, const NetMatchReport& report) {
  const Content content = contentFor(setup);
  MatchCore sim(content.scene, report.rules, Quantization::On);
  std::vector<WorldState> states{sim.state()};
  for (const AppliedTick& a : report.applied) {
    if (a.tick != sim.tickCount()) break;  // a second match: only the first is followed
    sim.tick(a.targets[0], a.targets[1]);
    if (sim.checksum() != a.checksum) throw std::runtime_error("the applied targets do not reproduce tick " + std::to_string(a.tick));
    states.push_back(sim.state());
  }
  return states;
}

}  // namespace sparring
