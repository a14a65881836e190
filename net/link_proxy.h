#pragma once
// A seeded, in-process impaired link (this kernel has no netem): a UDP proxy between
// clients and a server that delays, jitters, drops and duplicates datagrams in both
// directions. Clients connect to the proxy's port; each client gets its own upstream
// socket, so the server sees distinct peers. Real ENet runs on both ends, so its
// retransmission and sequencing are what get tested. Time is passed in (milliseconds
// of the caller's clock); the random decisions come from the seed.
#include <enet/enet.h>

#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <vector>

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

class LinkProxy {
 public:
  LinkProxy(const ENetAddress& server, const LinkProfile& profile, uint64_t seed);
  ~LinkProxy();
  LinkProxy(const LinkProxy&) = delete;
  LinkProxy& operator=(const LinkProxy&) = delete;

  uint16_t port() const { return port_; }
  // Receive what arrived, deliver what is due at `nowMs`.
  void pump(double nowMs);
  const LinkStats& stats() const { return stats_; }

 private:
  struct Datagram {
    double dueMs;
    ENetSocket from;      // the socket to send it out of
    ENetAddress to;
    std::vector<uint8_t> bytes;
  };
  struct Route {
    ENetAddress client;
    ENetSocket upstream;
  };
  void enqueue(ENetSocket out, const ENetAddress& to, const uint8_t* data, size_t n, double nowMs);
  void drain(ENetSocket s, double nowMs, Route* route);

  ENetAddress server_;
  LinkProfile profile_;
  std::mt19937_64 rng_;
  ENetSocket listen_;
  uint16_t port_ = 0;
  std::vector<Route> routes_;
  std::vector<Datagram> queue_;
  LinkStats stats_;
};

}  // namespace sparring::net
