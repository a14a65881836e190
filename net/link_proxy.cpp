#include "net/link_proxy.h"

#include <algorithm>
#include <stdexcept>

#include "net/enet_host.h"

namespace sparring::net {

LinkProfile linkProfile(const std::string& name) {
  if (name == "perfect") return {"perfect", 0, 0, 0, 0};
  if (name == "rtt100") return {"rtt100", 50, 0, 0, 0};
  if (name == "wan") return {"wan", 100, 20, 0.01, 0};
  if (name == "bad") return {"bad", 250, 100, 0.05, 0.10};
  if (name == "stress") return {"stress", 100, 20, 0.25, 0.25};
  throw std::invalid_argument("unknown link profile '" + name + "' (perfect, rtt100, wan, bad, stress)");
}

namespace {
ENetSocket openSocket(uint16_t port) {
  ENetSocket s = enet_socket_create(ENET_SOCKET_TYPE_DATAGRAM);
  if (s == ENET_SOCKET_NULL) throw std::runtime_error("link proxy: cannot create a UDP socket");
  ENetAddress a;
  a.host = ENET_HOST_ANY;
  a.port = port;
  if (enet_socket_bind(s, &a) != 0) {
    enet_socket_destroy(s);
    throw std::runtime_error("link proxy: cannot bind UDP port " + std::to_string(port));
  }
  enet_socket_set_option(s, ENET_SOCKOPT_NONBLOCK, 1);
  enet_socket_set_option(s, ENET_SOCKOPT_RCVBUF, 1 << 20);
  enet_socket_set_option(s, ENET_SOCKOPT_SNDBUF, 1 << 20);
  return s;
}
}  // namespace

LinkProxy::LinkProxy(const ENetAddress& server, const LinkProfile& profile, uint64_t seed)
    : server_(server), profile_(profile), rng_(seed) {
  ensureEnet();
  listen_ = openSocket(0);
  ENetAddress a;
  enet_socket_get_address(listen_, &a);
  port_ = a.port;
}

LinkProxy::~LinkProxy() {
  enet_socket_destroy(listen_);
  for (auto& r : routes_) enet_socket_destroy(r.upstream);
}

void LinkProxy::enqueue(ENetSocket out, const ENetAddress& to, const uint8_t* data, size_t n, double nowMs) {
  const int copies = copiesDelivered(profile_, rng_, stats_);
  for (int c = 0; c < copies; ++c)
    queue_.push_back({nowMs + oneWayDelayMs(profile_, rng_), out, to, std::vector<uint8_t>(data, data + n)});
}

void LinkProxy::drain(ENetSocket s, double nowMs, Route* route) {
  uint8_t buffer[65536];
  for (int i = 0; i < 10000; ++i) {
    ENetAddress from;
    ENetBuffer b{buffer, sizeof buffer};
    const int n = enet_socket_receive(s, &from, &b, 1);
    if (n <= 0) return;
    if (route) {  // from the server to this route's client, out of the listening socket
      enqueue(listen_, route->client, buffer, n, nowMs);
      continue;
    }
    auto it = std::find_if(routes_.begin(), routes_.end(), [&](const Route& r) {
      return r.client.host == from.host && r.client.port == from.port;
    });
    if (it == routes_.end()) {
      routes_.push_back({from, openSocket(0)});
      it = routes_.end() - 1;
    }
    enqueue(it->upstream, server_, buffer, n, nowMs);
  }
}

void LinkProxy::pump(double nowMs) {
  drain(listen_, nowMs, nullptr);
  for (size_t i = 0; i < routes_.size(); ++i) drain(routes_[i].upstream, nowMs, &routes_[i]);
  // Deliver what is due, earliest first (jitter reorders).
  std::stable_sort(queue_.begin(), queue_.end(), [](const Datagram& a, const Datagram& b) { return a.dueMs < b.dueMs; });
  size_t sent = 0;
  for (; sent < queue_.size() && queue_[sent].dueMs <= nowMs; ++sent) {
    Datagram& d = queue_[sent];
    ENetBuffer b{d.bytes.data(), d.bytes.size()};
    enet_socket_send(d.from, &d.to, &b, 1);
    ++stats_.forwarded;
  }
  queue_.erase(queue_.begin(), queue_.begin() + static_cast<long>(sent));
}

}  // namespace sparring::net
