#pragma once
// A seeded, in-process impaired link (this kernel has no netem): a UDP proxy between
// clients and a server that delays, jitters, drops and duplicates datagrams in both
// directions. Clients connect to the proxy's port; each client gets its own upstream
// socket, so the server sees distinct peers. Real ENet runs on both ends, so its
// retransmission and sequencing are what get tested. Time is passed in (milliseconds
// of the caller's clock); the random decisions come from the seed.
#include <cstdint>
#include <memory>
#include <string>

#include "net/address.h"
#include "net/link_profile.h"

namespace sparring::net {

class LinkProxy {
 public:
  // Listens on listenPort (0: any free port). Throws std::invalid_argument for a bad
  // server address, std::runtime_error when no socket can be bound.
  LinkProxy(const HostPort& server, const LinkProfile& profile, uint64_t seed, uint16_t listenPort = 0);
  ~LinkProxy();
  LinkProxy(const LinkProxy&) = delete;
  LinkProxy& operator=(const LinkProxy&) = delete;

  uint16_t port() const;
  // Receive what arrived, deliver what is due at `nowMs`.
  void pump(double nowMs);
  const LinkStats& stats() const;
  size_t clients() const;  // addresses that have sent through the proxy

 private:
  struct Sockets;  // ENet's sockets and addresses, which callers need not see
  std::unique_ptr<Sockets> s_;
};

}  // namespace sparring::net
