#pragma once
// How a simulated link is impaired, shared by the UDP proxy (link_proxy.h) and the
// in-process network (sim_transport.h).
#include <algorithm>
#include <random>
#include <string>

namespace sparring::net {

struct LinkProfile {
  std::string name = "perfect";
  double latencyMs = 0;    // one way, each direction
  double jitterMs = 0;     // uniform +- around the latency (reorders packets)
  double loss = 0;         // probability a datagram is dropped
  double duplicate = 0;    // probability a datagram is delivered twice
};

// The profiles mature libraries test with; throws std::invalid_argument for an unknown name.
// perfect: none; rtt100: 50 ms each way; wan: 100 +- 20 ms, 1 % loss; bad: 250 +- 100 ms,
// 5 % loss, 10 % duplicates; stress: 100 +- 20 ms, 25 % loss, 25 % duplicates.
LinkProfile linkProfile(const std::string& name);

struct LinkStats {
  long forwarded = 0, dropped = 0, duplicated = 0;
};

// How one datagram fares, drawn from rng in one fixed order (loss, then duplication):
// 0 copies arrive (lost), 1, or 2 (duplicated). Counts the loss or the duplicate.
inline int copiesDelivered(const LinkProfile& p, std::mt19937_64& rng, LinkStats& stats) {
  std::uniform_real_distribution<double> unit(0, 1);
  if (unit(rng) < p.loss) {
    ++stats.dropped;
    return 0;
  }
  const bool twice = unit(rng) < p.duplicate;
  if (twice) ++stats.duplicated;
  return twice ? 2 : 1;
}

// One copy's one-way delay: the latency +- uniform jitter, never negative.
inline double oneWayDelayMs(const LinkProfile& p, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0, 1);
  return std::max(0.0, p.latencyMs + p.jitterMs * (2 * unit(rng) - 1));
}

}  // namespace sparring::net
