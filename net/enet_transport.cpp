#include "net/enet_transport.h"

#include <cstddef>
#include <cstring>
#include <optional>
#include <stdexcept>

namespace sparring::net {
namespace {

bool send(ENetPeer* peer, Channel channel, std::span<const uint8_t> bytes) {
  const uint32_t flags = channel == kControlChannel ? ENET_PACKET_FLAG_RELIABLE : 0;
  ENetPacket* packet = enet_packet_create(bytes.data(), bytes.size(), flags);
  if (!packet) return false;
  if (enet_peer_send(peer, channel, packet) != 0) {
    enet_packet_destroy(packet);
    return false;
  }
  return true;
}

// The data field of the ENet CONNECT a datagram carries first, if it carries one. Read
// with ENet's own protocol structs: the header (2 bytes, 4 with the sent time), the
// checksum every Sparring host adds, then the command.
std::optional<uint32_t> connectData(std::span<const uint8_t> d, bool checksums) {
  if (d.size() < 2) return std::nullopt;
  const uint16_t peerId = static_cast<uint16_t>(d[0] << 8 | d[1]);
  if (peerId & ENET_PROTOCOL_HEADER_FLAG_COMPRESSED) return std::nullopt;
  size_t at = peerId & ENET_PROTOCOL_HEADER_FLAG_SENT_TIME ? sizeof(ENetProtocolHeader) : offsetof(ENetProtocolHeader, sentTime);
  if (checksums) at += sizeof(enet_uint32);
  ENetProtocolConnect connect;
  if (d.size() < at + sizeof connect) return std::nullopt;
  std::memcpy(&connect, d.data() + at, sizeof connect);
  if ((connect.header.command & ENET_PROTOCOL_COMMAND_MASK) != ENET_PROTOCOL_COMMAND_CONNECT) return std::nullopt;
  return ENET_NET_TO_HOST_32(connect.data);
}

void takePacket(ENetEvent& e, TransportEvent& event) {
  event.bytes.assign(e.packet->data, e.packet->data + e.packet->dataLength);
  enet_packet_destroy(e.packet);
}

}  // namespace

EnetServerTransport::EnetServerTransport(const std::string& bindAddress, uint16_t port, const UdpLimits& limits)
    : host_(createServerHost(bindAddress, port, limits.peers, limits.peersPerHost)), halfOpenSeconds_(limits.halfOpenSeconds) {
  host_->intercept = &EnetServerTransport::intercept;
}

EnetServerTransport::~EnetServerTransport() = default;

uint16_t EnetServerTransport::port() const { return boundPort(host_.get()); }

ENetPeer* EnetServerTransport::find(PeerId id) const {
  auto it = peers_.find(id);
  return it == peers_.end() ? nullptr : it->second;
}

// The transport whose host is being serviced on this thread: ENet's intercept hook has no user pointer.
thread_local EnetServerTransport* servicing = nullptr;

int ENET_CALLBACK EnetServerTransport::intercept(ENetHost*, ENetEvent*) {
  return servicing ? servicing->interceptDatagram() : 0;
}

bool EnetServerTransport::holdOffConnect(std::span<const uint8_t> datagram) {
  if (reservedSlots_ == 0) return false;
  const auto tag = connectData(datagram, host_->checksum != nullptr);
  if (!tag) return false;
  size_t free = 0;
  for (size_t i = 0; i < host_->peerCount; ++i) free += host_->peers[i].state == ENET_PEER_STATE_DISCONNECTED;
  if (free > reservedSlots_ || (*tag && holdsSeat_ && holdsSeat_(*tag))) return false;
  ++connectsHeldOff_;
  return true;
}

int EnetServerTransport::interceptDatagram() {
  const std::span<const uint8_t> datagram(host_->receivedData, host_->receivedDataLength);
  if (holdOffConnect(datagram)) return 1;
  if (!looksLikeStatusDatagram(datagram)) return 0;
  const auto nonce = decodeStatusQuery(datagram);
  if (nonce && status_ && statusLimiter_.allow(host_->receivedAddress.host, now_)) {
    std::vector<uint8_t> answer = encodeStatus(status_(), *nonce);
    ENetBuffer buffer{answer.data(), answer.size()};
    enet_socket_send(host_->socket, &host_->receivedAddress, &buffer, 1);
  }
  return 1;  // ours, answered or not: never ENet's
}

bool EnetServerTransport::poll(double now, TransportEvent& event) {
  if (!host_) return false;
  dropHalfOpen(now);
  resetLingering(now);
  now_ = now;
  struct Servicing {
    explicit Servicing(EnetServerTransport* t) { servicing = t; }
    ~Servicing() { servicing = nullptr; }
  } scope(this);
  ENetEvent e;
  // Events of peers we already let go are swallowed, so ids are never reused.
  while (enet_host_service(host_.get(), &e, 0) > 0) {
    event = TransportEvent{};
    switch (e.type) {
      case ENET_EVENT_TYPE_CONNECT: {
        halfOpen_.erase(e.peer);
        configurePeer(e.peer);
        const PeerId id = next_++;
        e.peer->data = reinterpret_cast<void*>(static_cast<uintptr_t>(id));
        peers_[id] = e.peer;
        event.type = TransportEvent::Type::Connect;
        event.peer = id;
        return true;
      }
      case ENET_EVENT_TYPE_DISCONNECT: {
        const PeerId id = static_cast<PeerId>(reinterpret_cast<uintptr_t>(e.peer->data));
        e.peer->data = nullptr;
        if (!id || !peers_.erase(id)) continue;
        event.type = TransportEvent::Type::Disconnect;
        event.peer = id;
        event.data = e.data;
        return true;
      }
      case ENET_EVENT_TYPE_RECEIVE: {
        const PeerId id = static_cast<PeerId>(reinterpret_cast<uintptr_t>(e.peer->data));
        if (!id || !peers_.count(id)) {
          enet_packet_destroy(e.packet);
          continue;
        }
        event.type = TransportEvent::Type::Receive;
        event.peer = id;
        takePacket(e, event);
        return true;
      }
      case ENET_EVENT_TYPE_NONE: break;
    }
  }
  return false;
}

void EnetServerTransport::dropHalfOpen(double now) {
  for (size_t i = 0; i < host_->peerCount; ++i) {
    ENetPeer* p = &host_->peers[i];
    const bool connecting = p->state == ENET_PEER_STATE_ACKNOWLEDGING_CONNECT ||
                            p->state == ENET_PEER_STATE_CONNECTION_PENDING ||
                            p->state == ENET_PEER_STATE_CONNECTION_SUCCEEDED;
    if (!connecting) {
      halfOpen_.erase(p);
      continue;
    }
    auto [it, inserted] = halfOpen_.emplace(p, now);
    if (!inserted && now - it->second > halfOpenSeconds_) {
      ++halfOpenDropped_;
      halfOpen_.erase(it);
      enet_peer_reset(p);
    }
  }
}

void EnetServerTransport::resetLingering(double now) {
  for (auto it = closing_.begin(); it != closing_.end();) {
    ENetPeer* p = it->first;
    const bool same = p->connectID == it->second.connectID && p->state != ENET_PEER_STATE_DISCONNECTED;
    if (!same) {
      it = closing_.erase(it);
    } else if (now >= it->second.deadline) {
      peers_.erase(static_cast<PeerId>(reinterpret_cast<uintptr_t>(p->data)));
      p->data = nullptr;
      enet_peer_reset(p);
      it = closing_.erase(it);
    } else {
      ++it;
    }
  }
}

void EnetServerTransport::send(PeerId peer, Channel channel, std::span<const uint8_t> bytes) {
  if (ENetPeer* p = find(peer)) net::send(p, channel, bytes);
}

void EnetServerTransport::disconnect(PeerId peer, uint32_t reason, Close when) {
  ENetPeer* p = find(peer);
  if (!p) return;
  if (when == Close::Now) {
    p->data = nullptr;
    peers_.erase(peer);
    enet_peer_disconnect_now(p, reason);
  } else {
    enet_peer_disconnect_later(p, reason);
    closing_[p] = {p->connectID, now_ + kCloseLingerSeconds};
  }
}

void EnetServerTransport::flush() {
  if (host_) enet_host_flush(host_.get());
}

std::string EnetServerTransport::address(PeerId peer) const {
  ENetPeer* p = find(peer);
  return p ? addressText(p->address) : "(gone)";
}

double EnetServerTransport::roundTripMs(PeerId peer) const {
  ENetPeer* p = find(peer);
  return p ? p->roundTripTime : 0;
}

bool EnetServerTransport::deliveredAll(PeerId peer) const {
  ENetPeer* p = find(peer);
  return !p || net::deliveredAll(p);
}

void EnetServerTransport::shutdown(uint32_t reason) {
  if (!host_) return;
  // "Later": after what is queued (a result, say) has gone; then a moment for the
  // goodbyes to be acknowledged, so that players hear why instead of timing out.
  for (auto& [id, p] : peers_) enet_peer_disconnect_later(p, reason);
  ENetEvent e;
  for (int i = 0; i < 50 && !peers_.empty() && enet_host_service(host_.get(), &e, 10) >= 0; ++i) {
    if (e.type == ENET_EVENT_TYPE_RECEIVE) enet_packet_destroy(e.packet);
    if (e.type == ENET_EVENT_TYPE_DISCONNECT)
      peers_.erase(static_cast<PeerId>(reinterpret_cast<uintptr_t>(e.peer->data)));
  }
  peers_.clear();
  host_.reset();
}

EnetClientTransport::EnetClientTransport(const ENetAddress& server) : server_(server) { ensureEnet(); }

EnetClientTransport::~EnetClientTransport() { close(); }

void EnetClientTransport::open(double) {
  close();
  host_ = createClientHost();
  peer_ = enet_host_connect(host_.get(), &server_, kChannelCount, seatTag_);
  if (!peer_) throw std::runtime_error("cannot start a connection to " + addressText(server_));
}

void EnetClientTransport::close() {
  if (host_) {
    closedSent_ += host_->totalSentData;
    closedReceived_ += host_->totalReceivedData;
  }
  host_.reset();
  peer_ = nullptr;
  connected_ = false;
}

void EnetClientTransport::ping() {
  if (peer_ && connected_) enet_peer_ping(peer_);
}

bool EnetClientTransport::poll(double, TransportEvent& event) {
  if (!host_) return false;
  ENetEvent e;
  while (enet_host_service(host_.get(), &e, 0) > 0) {
    event = TransportEvent{};
    event.peer = 1;
    switch (e.type) {
      case ENET_EVENT_TYPE_CONNECT:
        connected_ = true;
        configurePeer(peer_);
        event.type = TransportEvent::Type::Connect;
        return true;
      case ENET_EVENT_TYPE_DISCONNECT:
        event.type = TransportEvent::Type::Disconnect;
        event.data = e.data;
        close();
        return true;
      case ENET_EVENT_TYPE_RECEIVE:
        event.type = TransportEvent::Type::Receive;
        takePacket(e, event);
        return true;
      case ENET_EVENT_TYPE_NONE: break;
    }
  }
  return false;
}

void EnetClientTransport::send(PeerId, Channel channel, std::span<const uint8_t> bytes) {
  if (peer_ && connected_) net::send(peer_, channel, bytes);
}

void EnetClientTransport::disconnect(PeerId, uint32_t reason, Close when) {
  if (!host_ || !peer_) return;
  if (when == Close::Now || !connected_) {
    close();
    return;
  }
  enet_peer_disconnect(peer_, reason);
  // Give the goodbye a moment to leave, without waiting for the reply.
  ENetEvent e;
  for (int i = 0; i < 3 && enet_host_service(host_.get(), &e, 10) >= 0; ++i)
    if (e.type == ENET_EVENT_TYPE_RECEIVE) enet_packet_destroy(e.packet);
  close();
}

void EnetClientTransport::flush() {
  if (host_) enet_host_flush(host_.get());
}

}  // namespace sparring::net

namespace sparring::net {

HostPort parseHostPort(const std::string& text, uint16_t defaultPort) {
  const ENetAddress a = parseAddress(text, defaultPort);  // the one parser of addresses
  HostPort hp;
  const size_t colon = text.rfind(':');
  hp.host = colon == std::string::npos ? text : text.substr(0, colon);
  hp.port = a.port;
  return hp;
}

std::unique_ptr<ServerTransport> listenUdp(const std::string& bindAddress, uint16_t port, const UdpLimits& limits) {
  return std::make_unique<EnetServerTransport>(bindAddress, port, limits);
}

std::unique_ptr<ClientTransport> connectUdp(const std::string& address, uint16_t defaultPort) {
  return std::make_unique<EnetClientTransport>(parseAddress(address, defaultPort));
}

}  // namespace sparring::net
