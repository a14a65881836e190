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
Content contentFor(const NetMatchSetup& setup) {
  Content content = loadContent(setup.files, setup.assets);
  content.rules.rounds = setup.rounds;
  content.rules.roundSeconds = setup.roundSeconds;
  return content;
}

}  // namespace

NetMatchReport runNetMatch(const NetMatchSetup& setup, const LogSink& log) {
  NetMatchReport report;
  const Content content = contentFor(setup);
  report.rules = content.rules;
  ServerOptions so;
  so.port = 0;
  so.gameSpeed = setup.speed;
  so.matches = 1;
  so.recordTicks = true;
  so.overDuration = 0.5;
  MatchServer server(content, so, [&](const std::string& l) { log("server: " + l); });

  ENetAddress serverAddress = net::parseAddress("127.0.0.1", server.port());
  std::unique_ptr<net::LinkProxy> proxy;
  if (setup.link.name != "perfect") {
    proxy = std::make_unique<net::LinkProxy>(serverAddress, setup.link, setup.seed);
    serverAddress.port = proxy->port();
  }

  std::unique_ptr<NetPlayer> bots[2];
  std::unique_ptr<AiCommander> ai[2];
  const auto start = std::chrono::steady_clock::now();
  auto clock = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  for (int b = 0; b < 2; ++b) {
    Content mine = content;
    ControllerSettings& cs = mine.controller;
    cs.evaluationsPerTick = setup.evaluations;
    cs.deadlineSeconds = 0;
    cs.seed = setup.seed + b;
    if (setup.population > 0) cs.population = setup.population;
    NetPlayerOptions po;
    po.name = b == 0 ? "bot-red" : "bot-blue";
    po.recordActions = true;
    bots[b] = std::make_unique<NetPlayer>(mine, po, [&log, b](const std::string& l) {
      log(std::string(b == 0 ? "red bot: " : "blue bot: ") + l);
    });
    bots[b]->connect(serverAddress, clock());
    // Connect one after the other so the slots are assigned in order.
    for (double until = clock() + 20; clock() < until && bots[b]->status() != NetPlayer::Status::Lobby;) {
      server.update(clock());
      if (proxy) proxy->pump(clock() * 1e3);
      for (int j = 0; j <= b; ++j) bots[j]->update(clock());
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    if (bots[b]->status() != NetPlayer::Status::Lobby) {
      report.failure = std::string("bot ") + po.name + " could not join (" + statusName(bots[b]->status()) + ")";
      return report;
    }
  }
  for (int b = 0; b < 2; ++b) {
    const int self = bots[b]->slot();
    ai[b] = std::make_unique<AiCommander>(self, setup.seed + 10 + b, setup.difficulty);
    AiCommander* commander = ai[b].get();
    bots[b]->setCommandSource([commander](const World& w, int, double dt) { return commander->decide(w, dt); });
  }

  // Each bot plans on its own thread, as on its own machine; the server and the link
  // run here. Each NetPlayer and the server own their ENet host, so nothing is shared.
  std::atomic<bool> stop{false};
  std::atomic<int> lost{0};
  // What the main thread may know of a bot while its thread runs.
  std::atomic<bool> heard[2] = {false, false}, reconnecting[2] = {false, false};
  std::vector<std::thread> threads;
  for (int i = 0; i < 2; ++i)
    threads.emplace_back([&, i, bot = bots[i].get()] {
      while (!stop) {
        bot->update(clock());
        reconnecting[i] = bot->status() == NetPlayer::Status::Reconnecting;
        if (bot->matchOver().has_value()) {
          heard[i] = true;
          return;
        }
        if (bot->status() == NetPlayer::Status::Disconnected || bot->status() == NetPlayer::Status::Refused) {
          ++lost;
          return;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(300));
      }
    });
  while (!server.finished() || server.phase() == net::Phase::Running) {
    const double now = clock();
    if (now > setup.timeoutSeconds) {
      report.failure = "the match did not finish within " + std::to_string(setup.timeoutSeconds) + " s";
      break;
    }
    if (lost) {
      report.failure = "a bot lost its connection";
      break;
    }
    server.update(now);
    if (proxy) proxy->pump(now * 1e3);
    if (setup.everyLoop) setup.everyLoop(now);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  // The bots hear the result (reliable, so through any loss).
  for (double until = clock() + 10; clock() < until && report.failure.empty();) {
    if (lost) break;
    if ((heard[0] || reconnecting[0]) && (heard[1] || reconnecting[1]) && clock() > until - 5) break;
    if (heard[0] && heard[1]) break;
    server.update(clock());
    if (proxy) proxy->pump(clock() * 1e3);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  stop = true;
  for (auto& t : threads) t.join();
  // A bot still reconnecting (its link died on a very lossy profile) did not fail the
  // match; one that is connected must have heard the result.
  for (int i = 0; i < 2; ++i)
    if (report.failure.empty() && !heard[i] && bots[i]->status() != NetPlayer::Status::Reconnecting)
      report.failure = "a bot never heard the match result";
  report.wallSeconds = clock();
  report.completed = report.failure.empty() && !server.results().empty();
  if (!server.results().empty()) report.result = server.results().back();
  report.server = server.stats();
  report.applied = server.applied();
  if (proxy) report.link = proxy->stats();
  for (int b = 0; b < 2; ++b) {
    const int c = bots[b]->slot();
    if (c < 0) continue;
    report.players[c] = bots[b]->stats();
    if (!bots[b]->sentLog().empty()) report.sent[c] = bots[b]->sentLog().back();
    if (bots[b]->snapshot()) {
      report.lastSnapshotTick[c] = bots[b]->snapshot()->tick;
      report.lastSnapshotChecksum[c] = bots[b]->snapshot()->checksum;
    }
    report.bytesSent[c] = bots[b]->bytesSent();
    report.bytesReceived[c] = bots[b]->bytesReceived();
    report.lead[c] = bots[b]->lead();
    report.roundTripMs[c] = bots[b]->roundTripMs();
  }
  for (auto& b : bots) b->disconnect();
  // Let the server see the goodbyes.
  for (int i = 0; i < 20; ++i) {
    server.update(clock());
    if (proxy) proxy->pump(clock() * 1e3);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return report;
}

MatchResult replayLocally(const NetMatchSetup& setup, const NetMatchReport& report) {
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
    if (sim.match().over()) break;
  }
  MatchResult r;
  r.outcome = sim.match().outcome();
  r.winner = sim.match().winner();
  for (int c = 0; c < 2; ++c) {
    r.health[c] = sim.match().health(c);
    r.landed[c] = sim.match().punchesLanded(c);
  }
  r.ticks = sim.tickCount();
  r.finalChecksum = sim.checksum();
  return r;
}

}  // namespace sparring
