#include "game/client/lan_browser.h"

#include <algorithm>
#include <chrono>

namespace sparring {

std::vector<net::FoundServer> withoutDuplicates(std::vector<net::FoundServer> found) {
  auto port = [](const net::FoundServer& f) { return f.address.substr(f.address.rfind(':') + 1); };
  auto same = [&](const net::FoundServer& a, const net::FoundServer& b) {
    return port(a) == port(b) && a.status.name == b.status.name && a.status.gameVersion == b.status.gameVersion &&
           a.status.matchesPlayed == b.status.matchesPlayed;
  };
  std::vector<net::FoundServer> kept;
  // Loopback answers first, so that they are the ones kept.
  std::stable_partition(found.begin(), found.end(), [](const net::FoundServer& f) { return f.address.rfind("127.", 0) == 0; });
  for (auto& f : found) {
    bool dup = false;
    for (const auto& k : kept) dup |= same(f, k);
    if (!dup) kept.push_back(std::move(f));
  }
  return kept;
}

void LanBrowser::refresh(uint16_t port, double seconds) {
  if (pending_.valid()) return;
  pending_ = std::async(std::launch::async, [port, seconds] {
    const net::HostPort to[2] = {{net::kBroadcastHost, port}, {"127.0.0.1", port}};
    return withoutDuplicates(net::queryServers(to, seconds));
  });
}

bool LanBrowser::poll() {
  if (!pending_.valid() || pending_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
  try {
    servers_ = pending_.get();
    error_.clear();
  } catch (const std::exception& e) {
    servers_.clear();
    error_ = e.what();
  }
  searched_ = true;
  return true;
}

}  // namespace sparring
