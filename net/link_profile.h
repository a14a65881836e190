#pragma once
// How a simulated link is impaired, shared by the UDP proxy (link_proxy.h) and the
// in-process network (sim_transport.h).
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

}  // namespace sparring::net
