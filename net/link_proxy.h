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

#include "net/link_profile.h"

namespace sparring::net {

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
