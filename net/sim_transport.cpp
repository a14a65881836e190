#include "net/sim_transport.h"

#include <string>

#include <algorithm>
#include <map>
#include <random>
#include <stdexcept>

namespace sparring::net {

// Everything in flight, and who is connected to whom. Endpoints hold a shared_ptr,
// so a transport may outlive the SimNetwork object that made it.
struct SimNetwork::Impl {
  enum class Kind { Connect, Accept, Data, Close };
  struct Packet {
    double due = 0;
    uint64_t order = 0;      // ties at one due time keep the sending order
    int conn = 0;
    bool toServer = false;
    Kind kind = Kind::Data;
    Channel channel = kControlChannel;
    uint32_t reason = 0;
    uint64_t sequence = 0;   // unreliable channels: per connection, direction and channel
    std::vector<uint8_t> bytes;
    bool retransmitted = false;  // reliable: its first copy was lost
  };
  struct Conn {
    uint16_t port = 0;
    std::string host = "sim";  // what the server sees as the client's address (host:connection)
    PeerId serverPeer = 0;   // 0 until the server accepted
    bool clientOpen = true, serverOpen = true;
    double reliableDue[2] = {0, 0};            // [toServer]: the newest reliable packet's arrival
    uint64_t sent[2][kChannelCount] = {}, delivered[2][kChannelCount] = {};
    double silentSince = -1;                   // the client vanished: the server notices later
    double severedAt = -1;                     // the cable was pulled: both sides notice later
  };

  LinkProfile profile;
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> unit{0, 1};
  double now = 0;
  uint64_t order = 0;
  std::vector<Packet> inFlight;
  std::vector<Conn> conns;
  std::map<uint16_t, bool> listening;
  std::vector<int> clientConn;                 // per client(): its current connection (-1: none)
  double reportedRoundTripMs = -1;             // < 0: the profile's true one
  double roundTripMs() const { return reportedRoundTripMs >= 0 ? reportedRoundTripMs : 2 * profile.latencyMs; }
  LinkStats stats;

  Impl(const LinkProfile& p, uint64_t seed) : profile(p), rng(seed) {}

  double delay() { return oneWayDelayMs(profile, rng) / 1000; }
  // A reliable packet is never lost: each loss costs it a retransmission timeout.
  double retransmission() const { return std::max(0.2, (2 * profile.latencyMs + 4 * profile.jitterMs) / 1000); }

  // Sends a packet on connection `conn` at the network's current time.
  void post(int conn, bool toServer, Kind kind, Channel channel = kControlChannel, uint32_t reason = 0,
            std::span<const uint8_t> bytes = {}) {
    Packet p;
    p.conn = conn, p.toServer = toServer, p.kind = kind, p.channel = channel, p.reason = reason;
    p.bytes.assign(bytes.begin(), bytes.end());
    const int dir = p.toServer ? 1 : 0;
    Conn& c = conns[p.conn];
    if (c.severedAt >= 0) {
      ++stats.dropped;
      return;
    }
    const bool reliable = p.kind != Kind::Data || p.channel == kControlChannel;
    if (reliable) {
      double due = now + delay();
      while (unit(rng) < profile.loss) {
        ++stats.dropped;
        due += retransmission();
        p.retransmitted = true;
      }
      p.due = std::max(due, c.reliableDue[dir]);  // in order
      c.reliableDue[dir] = p.due;
      p.order = order++;
      ++stats.forwarded;
      inFlight.push_back(std::move(p));
      return;
    }
    p.sequence = ++c.sent[dir][p.channel];
    const int copies = copiesDelivered(profile, rng, stats);
    for (int k = 0; k < copies; ++k) {
      Packet q = p;
      q.due = now + delay();
      q.order = order++;
      ++stats.forwarded;
      inFlight.push_back(std::move(q));
    }
  }

  // The earliest packet due by `t` for one side (the server at `port`, or connection `conn`'s client).
  bool take(double t, bool toServer, uint16_t port, int conn, Packet& out) {
    now = std::max(now, t);
    auto best = inFlight.end();
    for (auto it = inFlight.begin(); it != inFlight.end(); ++it) {
      if (it->toServer != toServer || it->due > t) continue;
      if (toServer ? conns[it->conn].port != port : it->conn != conn) continue;
      if (best == inFlight.end() || it->due < best->due || (it->due == best->due && it->order < best->order)) best = it;
    }
    if (best == inFlight.end()) return false;
    out = std::move(*best);
    inFlight.erase(best);
    return true;
  }

  bool pendingReliable(int conn, bool toServer) const {
    for (const Packet& p : inFlight)
      if (p.conn == conn && p.toServer == toServer && p.due > now && (p.kind != Kind::Data || p.channel == kControlChannel))
        return true;
    return false;
  }
};

namespace {

using Impl = SimNetwork::Impl;

class SimServer : public ServerTransport {
 public:
  SimServer(std::shared_ptr<Impl> net, uint16_t port) : net_(std::move(net)), port_(port) { net_->listening[port] = true; }
  ~SimServer() override { shutdown(0); }

  bool poll(double now, TransportEvent& e) override {
    if (!open_) return false;
    // A vanished client is noticed after the timeout, like ENet's.
    for (size_t i = 0; i < net_->conns.size(); ++i) {
      Impl::Conn& c = net_->conns[i];
      const bool vanished = !c.clientOpen && c.silentSince >= 0 && now - c.silentSince >= kSimPeerTimeoutSeconds;
      const bool severed = c.severedAt >= 0 && now - c.severedAt >= kSimPeerTimeoutSeconds;
      if (c.port == port_ && c.serverPeer && c.serverOpen && (vanished || severed)) {
        c.serverOpen = false;
        e = TransportEvent{TransportEvent::Type::Disconnect, c.serverPeer, 0, {}};
        return true;
      }
    }
    Impl::Packet p;
    while (net_->take(now, true, port_, -1, p)) {
      Impl::Conn& c = net_->conns[p.conn];
      if (!c.serverOpen) continue;
      switch (p.kind) {
        case Impl::Kind::Connect: {
          if (c.serverPeer) continue;  // a duplicate
          c.serverPeer = next_++;
          byPeer_[c.serverPeer] = p.conn;
          net_->post(p.conn, false, Impl::Kind::Accept);
          e = TransportEvent{TransportEvent::Type::Connect, c.serverPeer, 0, {}};
          return true;
        }
        case Impl::Kind::Data: {
          if (!c.serverPeer) continue;
          uint64_t& newest = c.delivered[1][p.channel];
          if (p.channel != kControlChannel) {
            if (p.sequence <= newest) continue;  // sequenced: older than one already delivered
            newest = p.sequence;
          }
          received_ += p.bytes.size();
          e = TransportEvent{TransportEvent::Type::Receive, c.serverPeer, 0, std::move(p.bytes)};
          return true;
        }
        case Impl::Kind::Close:
          c.serverOpen = false;
          if (!c.serverPeer) continue;
          e = TransportEvent{TransportEvent::Type::Disconnect, c.serverPeer, p.reason, {}};
          return true;
        case Impl::Kind::Accept: break;
      }
    }
    return false;
  }

  void send(PeerId peer, Channel channel, std::span<const uint8_t> bytes) override {
    const int conn = find(peer);
    if (conn < 0 || !net_->conns[conn].clientOpen) return;
    sent_ += bytes.size();
    net_->post(conn, false, Impl::Kind::Data, channel, 0, bytes);
  }

  void disconnect(PeerId peer, uint32_t reason, Close) override {
    const int conn = find(peer);
    if (conn < 0) return;
    // Either way the goodbye follows what is queued (the link keeps order) and no
    // Disconnect event comes back here.
    net_->conns[conn].serverOpen = false;
    byPeer_.erase(peer);
    if (net_->conns[conn].clientOpen) net_->post(conn, false, Impl::Kind::Close, kControlChannel, reason);
  }

  void flush() override {}
  std::string address(PeerId peer) const override {
    const int conn = find(peer);
    return (conn < 0 ? std::string("sim") : net_->conns[conn].host) + ":" + std::to_string(conn);
  }
  double roundTripMs(PeerId) const override { return net_->roundTripMs(); }
  bool deliveredAll(PeerId peer) const override {
    const int conn = find(peer);
    return conn < 0 || !net_->pendingReliable(conn, false);
  }
  uint64_t bytesSent() const override { return sent_; }
  uint64_t bytesReceived() const override { return received_; }
  uint16_t port() const override { return port_; }

  void shutdown(uint32_t reason) override {
    if (!open_) return;
    open_ = false;
    // A closed host retransmits nothing: what still needed a retransmission is lost.
    auto& flight = net_->inFlight;
    flight.erase(std::remove_if(flight.begin(), flight.end(),
                                [&](const Impl::Packet& p) {
                                  return !p.toServer && p.retransmitted && net_->conns[p.conn].port == port_;
                                }),
                 flight.end());
    std::vector<PeerId> peers;
    for (auto& [peer, conn] : byPeer_) peers.push_back(peer);
    for (PeerId p : peers) disconnect(p, reason, Close::AfterQueued);
    net_->listening.erase(port_);
  }

 private:
  int find(PeerId peer) const {
    auto it = byPeer_.find(peer);
    return it == byPeer_.end() ? -1 : it->second;
  }

  std::shared_ptr<Impl> net_;
  uint16_t port_;
  bool open_ = true;
  PeerId next_ = 1;
  std::map<PeerId, int> byPeer_;
  uint64_t sent_ = 0, received_ = 0;
};

class SimClient : public ClientTransport {
 public:
  SimClient(std::shared_ptr<Impl> net, uint16_t port, std::string host)
      : net_(std::move(net)), port_(port), host_(std::move(host)), index_(static_cast<int>(net_->clientConn.size())) {
    net_->clientConn.push_back(-1);
  }
  ~SimClient() override { close(); }

  void open(double now) override {
    close();
    net_->now = std::max(net_->now, now);
    conn_ = static_cast<int>(net_->conns.size());
    Impl::Conn c;
    c.port = port_;
    c.host = host_;
    net_->conns.push_back(c);
    net_->clientConn[index_] = conn_;
    connected_ = false;
    if (net_->listening.count(port_)) net_->post(conn_, true, Impl::Kind::Connect);
    // No server there: the attempt goes unanswered, as on a real network.
  }

  void close() override {
    if (conn_ < 0) return;
    Impl::Conn& c = net_->conns[conn_];
    c.clientOpen = false;
    c.silentSince = net_->now;
    conn_ = -1;
    connected_ = false;
  }

  bool isOpen() const override { return conn_ >= 0; }
  PeerId server() const override { return connected_ ? 1 : 0; }
  std::string serverAddress() const override { return "sim:" + std::to_string(port_); }

  bool poll(double now, TransportEvent& e) override {
    if (conn_ < 0) return false;
    if (const double cut = net_->conns[conn_].severedAt; cut >= 0 && now - cut >= kSimPeerTimeoutSeconds) {
      close();
      e = TransportEvent{TransportEvent::Type::Disconnect, 1, 0, {}};  // timed out
      return true;
    }
    Impl::Packet p;
    while (net_->take(now, false, 0, conn_, p)) {
      Impl::Conn& c = net_->conns[conn_];
      switch (p.kind) {
        case Impl::Kind::Accept:
          if (connected_) continue;
          connected_ = true;
          e = TransportEvent{TransportEvent::Type::Connect, 1, 0, {}};
          return true;
        case Impl::Kind::Data: {
          uint64_t& newest = c.delivered[0][p.channel];
          if (p.channel != kControlChannel) {
            if (p.sequence <= newest) continue;
            newest = p.sequence;
          }
          received_ += p.bytes.size();
          e = TransportEvent{TransportEvent::Type::Receive, 1, 0, std::move(p.bytes)};
          return true;
        }
        case Impl::Kind::Close:
          c.clientOpen = false;
          conn_ = -1;
          connected_ = false;
          e = TransportEvent{TransportEvent::Type::Disconnect, 1, p.reason, {}};
          return true;
        case Impl::Kind::Connect: break;
      }
    }
    return false;
  }

  void send(PeerId, Channel channel, std::span<const uint8_t> bytes) override {
    if (conn_ < 0 || !connected_) return;
    sent_ += bytes.size();
    net_->post(conn_, true, Impl::Kind::Data, channel, 0, bytes);
  }

  void disconnect(PeerId, uint32_t reason, Close) override {
    if (conn_ < 0) return;
    if (connected_) net_->post(conn_, true, Impl::Kind::Close, kControlChannel, reason);
    net_->conns[conn_].clientOpen = false;
    net_->conns[conn_].silentSince = -1;  // it said goodbye: no timeout to wait for
    conn_ = -1;
    connected_ = false;
  }

  void flush() override {}
  std::string address(PeerId) const override { return serverAddress(); }
  double roundTripMs(PeerId) const override { return connected_ ? net_->roundTripMs() : 0; }
  bool deliveredAll(PeerId) const override { return conn_ < 0 || !net_->pendingReliable(conn_, true); }
  uint64_t bytesSent() const override { return sent_; }
  uint64_t bytesReceived() const override { return received_; }

 private:
  std::shared_ptr<Impl> net_;
  uint16_t port_;
  std::string host_;
  int index_;
  int conn_ = -1;
  bool connected_ = false;
  uint64_t sent_ = 0, received_ = 0;
};

}  // namespace

SimNetwork::SimNetwork(const LinkProfile& profile, uint64_t seed) : impl_(std::make_shared<Impl>(profile, seed)) {}
SimNetwork::~SimNetwork() = default;

std::unique_ptr<ServerTransport> SimNetwork::listen(uint16_t port) {
  if (impl_->listening.count(port)) throw std::runtime_error("sim network: port " + std::to_string(port) + " is taken");
  return std::make_unique<SimServer>(impl_, port);
}

std::unique_ptr<ClientTransport> SimNetwork::client(uint16_t port, const std::string& host) {
  return std::make_unique<SimClient>(impl_, port, host);
}

const LinkStats& SimNetwork::stats() const { return impl_->stats; }

void SimNetwork::setReportedRoundTrip(double ms) { impl_->reportedRoundTripMs = ms; }

void SimNetwork::sever(int client, double now) {
  if (client < 0 || client >= static_cast<int>(impl_->clientConn.size()))
    throw std::invalid_argument("sim network: no client " + std::to_string(client));
  const int conn = impl_->clientConn[client];
  if (conn < 0) return;
  impl_->now = std::max(impl_->now, now);
  impl_->conns[conn].severedAt = impl_->now;
  auto& flight = impl_->inFlight;
  flight.erase(std::remove_if(flight.begin(), flight.end(), [&](const Impl::Packet& p) { return p.conn == conn; }),
               flight.end());
}

}  // namespace sparring::net
