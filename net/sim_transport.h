#pragma once
// An in-process network in virtual time: a server's transport and any number of
// clients' transports joined by simulated links with a LinkProfile's latency, jitter,
// loss and duplication (seeded). Like ENet: the control channel is reliable and
// ordered (a lost packet arrives a retransmission later), the other channels are
// unreliable and sequenced (an older packet than one already delivered is dropped),
// a peer that vanishes without a word is noticed after a timeout, and a server that
// shuts down loses what still needed a retransmission. Nothing reads a
// clock: what is due is decided by the times the endpoints pass to poll(), so a match
// over it is deterministic and runs as fast as the CPU allows. For tests and benches
// of the game logic; the real transport is enet_transport.h.
#include <memory>

#include "net/link_profile.h"
#include "net/transport.h"

namespace sparring::net {

class SimNetwork {
 public:
  SimNetwork(const LinkProfile& profile, uint64_t seed);
  ~SimNetwork();

  // The server's end at a port (one server per port).
  std::unique_ptr<ServerTransport> listen(uint16_t port = kDefaultPort);
  // A client's end that connects to that port on open(); the server sees it at
  // "HOST:N" (N: the connection), so clients given one host share an address.
  std::unique_ptr<ClientTransport> client(uint16_t port = kDefaultPort, const std::string& host = "sim");
  const LinkStats& stats() const;
  // Pull the cable of the k-th client made by client() (0-based), at `now`: its current
  // connection carries nothing more, and each side notices by timeout.
  void sever(int client, double now);
  // What both ends report as the round trip (default: the profile's true 2 x latency).
  // ENet's estimate starts at 500 ms and learns from acknowledgements; a wrong one
  // tests that the lead adapts by what the server sees rather than trusting it.
  void setReportedRoundTrip(double ms);

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

constexpr double kSimPeerTimeoutSeconds = 2;  // a silent, vanished peer is noticed after this

}  // namespace sparring::net
