#include "net/link_proxy.h"

#include <algorithm>
#include <random>
#include <stdexcept>
#include <vector>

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

struct LinkProxy::Sockets {
  struct Datagram {
    double dueMs;
    ENetSocket from;  // the socket to send it out of
    ENetAddress to;
    std::vector<uint8_t> bytes;
  };
  struct Route {
    ENetAddress client;
    ENetSocket upstream;
  };
  ENetAddress server;
  LinkProfile profile;
  std::mt19937_64 rng;
  ENetSocket listen;
  uint16_t port = 0;
  std::vector<Route> routes;
  std::vector<Datagram> queue;
  LinkStats stats;

  void enqueue(ENetSocket out, const ENetAddress& to, const uint8_t* data, size_t n, double nowMs) {
    const int copies = copiesDelivered(profile, rng, stats);
    for (int c = 0; c < copies; ++c)
      queue.push_back({nowMs + oneWayDelayMs(profile, rng), out, to, std::vector<uint8_t>(data, data + n)});
  }

  void drain(ENetSocket s, double nowMs, Route* route) {
    uint8_t buffer[65536];
    for (int i = 0; i < 10000; ++i) {
      ENetAddress from;
      ENetBuffer b{buffer, sizeof buffer};
      const int n = enet_socket_receive(s, &from, &b, 1);
      if (n <= 0) return;
      if (route) {  // from the server to this route's client, out of the listening socket
        enqueue(listen, route->client, buffer, static_cast<size_t>(n), nowMs);
        continue;
      }
      auto it = std::find_if(routes.begin(), routes.end(), [&](const Route& r) {
        return r.client.host == from.host && r.client.port == from.port;
      });
      if (it == routes.end()) {
        routes.push_back({from, openSocket(0)});
        it = routes.end() - 1;
      }
      enqueue(it->upstream, server, buffer, static_cast<size_t>(n), nowMs);
    }
  }
};

LinkProxy::LinkProxy(const HostPort& server, const LinkProfile& profile, uint64_t seed, uint16_t listenPort)
    : s_(std::make_unique<Sockets>()) {
  ensureEnet();
  s_->server = parseAddress(server.text(), server.port);
  s_->profile = profile;
  s_->rng.seed(seed);
  s_->listen = openSocket(listenPort);
  ENetAddress a;
  enet_socket_get_address(s_->listen, &a);
  s_->port = a.port;
}

LinkProxy::~LinkProxy() {
  enet_socket_destroy(s_->listen);
  for (auto& r : s_->routes) enet_socket_destroy(r.upstream);
}

uint16_t LinkProxy::port() const { return s_->port; }
const LinkStats& LinkProxy::stats() const { return s_->stats; }
size_t LinkProxy::clients() const { return s_->routes.size(); }

void LinkProxy::pump(double nowMs) {
  s_->drain(s_->listen, nowMs, nullptr);
  for (size_t i = 0; i < s_->routes.size(); ++i) s_->drain(s_->routes[i].upstream, nowMs, &s_->routes[i]);
  // Deliver what is due, earliest first (jitter reorders).
  auto& queue = s_->queue;
  std::stable_sort(queue.begin(), queue.end(), [](const auto& a, const auto& b) { return a.dueMs < b.dueMs; });
  size_t sent = 0;
  for (; sent < queue.size() && queue[sent].dueMs <= nowMs; ++sent) {
    auto& d = queue[sent];
    ENetBuffer b{d.bytes.data(), d.bytes.size()};
    enet_socket_send(d.from, &d.to, &b, 1);
    ++s_->stats.forwarded;
  }
  queue.erase(queue.begin(), queue.begin() + static_cast<long>(sent));
}

}  // namespace sparring::net
