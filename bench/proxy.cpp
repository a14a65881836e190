// `sparring-bench proxy`: the link profiles as a standing UDP proxy, so that a person can
// play a real client through `wan` against a server (and a bot) on this machine.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <thread>

#include "bench/common.h"
#include "bench/net.h"
#include "cli/shared_options.h"
#include "net/address.h"
#include "net/link_proxy.h"

namespace sparring::bench {
namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

struct ProxyOptions {
  std::string link = "wan", to, json;
  uint16_t listen = 27961;
  uint64_t seed = 1;
  double seconds = 0, reportEvery = 10;
};

void printStats(const net::LinkStats& s, size_t clients, double seconds) {
  std::printf("proxy: %.0f s, %zu client(s): %ld datagrams forwarded, %ld dropped, %ld duplicated\n", seconds, clients,
              s.forwarded, s.dropped, s.duplicated);
  std::fflush(stdout);
}

void runProxy(const ProxyOptions& o) {
  const net::LinkProfile profile = net::linkProfile(o.link);
  const net::HostPort to = net::parseHostPort(o.to);
  net::LinkProxy proxy(to, profile, o.seed, o.listen);
  std::printf("proxy: %s (%.0f +- %.0f ms each way, %.0f %% loss, %.0f %% duplicates) from UDP port %u to %s; Ctrl+C stops\n",
              profile.name.c_str(), profile.latencyMs, profile.jitterMs, profile.loss * 100, profile.duplicate * 100, proxy.port(),
              to.text().c_str());
  std::fflush(stdout);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  const auto start = Clock::now();
  double nextReport = o.reportEvery;
  for (;;) {
    const double now = secondsSince(start);
    if (g_stop || (o.seconds > 0 && now >= o.seconds)) break;
    proxy.pump(now * 1e3);
    if (o.reportEvery > 0 && now >= nextReport) {
      printStats(proxy.stats(), proxy.clients(), now);
      nextReport += o.reportEvery;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  const double elapsed = secondsSince(start);
  printStats(proxy.stats(), proxy.clients(), elapsed);
  const net::LinkStats& s = proxy.stats();
  writeJson(o.json, {{"link", profile.name}, {"seconds", elapsed}, {"clients", proxy.clients()}, {"forwarded", s.forwarded},
                     {"dropped", s.dropped}, {"duplicated", s.duplicated}});
}

}  // namespace

void addProxyCommand(CLI::App& app) {
  auto o = std::make_shared<ProxyOptions>();
  auto* cmd = app.add_subcommand("proxy", "A UDP proxy that impairs a link as a profile does: play a real client through it");
  cmd->add_option("--link", o->link, "Link profile (one-way delays): perfect, rtt100, wan, bad, stress")->capture_default_str();
  cmd->add_option("--listen", o->listen, "UDP port clients connect to")->capture_default_str()->check(CLI::Range(1, 65535));
  cmd->add_option("--to", o->to, "The server, HOST:PORT")->required();
  cli::addSeed(*cmd, o->seed, "Seed of the link's losses, duplicates and delays");
  cmd->add_option("--seconds", o->seconds, "Stop after this many seconds (0: on Ctrl+C or SIGTERM)")
      ->capture_default_str()->check(CLI::Range(0.0, 1e7));
  cmd->add_option("--report-every", o->reportEvery, "Print the counts every this many seconds (0: only at the end)")
      ->capture_default_str()->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--json", o->json, "At the end, write the counts to this JSON file");
  cmd->callback([o] {
    net::linkProfile(o->link);  // an unknown name is refused before any socket opens
    net::parseHostPort(o->to);
    runProxy(*o);
  });
}

}  // namespace sparring::bench
