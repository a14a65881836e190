#pragma once
// The transports over real UDP, through ENet set up as enet_host.h describes.
#include <unordered_map>

#include "net/enet_host.h"
#include "net/transport.h"

namespace sparring::net {

class EnetServerTransport : public ServerTransport {
 public:
  // Throws std::runtime_error naming the address if the port cannot be bound.
  // Connections that stay half-open longer than limits.halfOpenSeconds are reset: they
  // take a peer slot with no event to us.
  EnetServerTransport(const std::string& bindAddress, uint16_t port, const UdpLimits& limits);
  static constexpr double kCloseLingerSeconds = 0.5;  // for a closed peer's last packets to be acknowledged
  ~EnetServerTransport() override;

  bool poll(double now, TransportEvent& event) override;
  void send(PeerId peer, Channel channel, std::span<const uint8_t> bytes) override;
  void disconnect(PeerId peer, uint32_t reason, Close when) override;
  void flush() override;
  std::string address(PeerId peer) const override;
  double roundTripMs(PeerId peer) const override;
  bool deliveredAll(PeerId peer) const override;
  uint64_t bytesSent() const override { return host_ ? host_->totalSentData : 0; }
  uint64_t bytesReceived() const override { return host_ ? host_->totalReceivedData : 0; }
  uint16_t port() const override;
  long halfOpenDropped() const override { return halfOpenDropped_; }
  void shutdown(uint32_t reason) override;
  void answerStatusQueries(std::function<ServerStatus()> status) override { status_ = std::move(status); }
  long statusQueriesRefused() const override { return statusLimiter_.refused(); }
  void reserveSlots(size_t slots, std::function<bool(uint32_t)> holdsSeat) override {
    reservedSlots_ = slots, holdsSeat_ = std::move(holdsSeat);
  }
  long connectsHeldOff() const override { return connectsHeldOff_; }

 private:
  // Whether a connect (the datagram's ENet CONNECT, if it is one) must be dropped: only
  // reserved slots are free, and it carries no seat's tag.
  bool holdOffConnect(std::span<const uint8_t> datagram);
  ENetPeer* find(PeerId id) const;
  void dropHalfOpen(double now);
  // ENet's intercept hook: our status datagrams are answered (or dropped) here, the rest go to ENet.
  static int ENET_CALLBACK intercept(ENetHost* host, ENetEvent* event);
  int interceptDatagram();

  HostPtr host_;
  double halfOpenSeconds_;
  PeerId next_ = 1;
  std::unordered_map<PeerId, ENetPeer*> peers_;
  std::unordered_map<ENetPeer*, double> halfOpen_;  // ENet-level connects in progress, first seen
  // Peers we closed after their queued packets (a Refuse): reset if they have not gone
  // by the deadline, so that a client that never acknowledges cannot hold the slot for
  // ENet's whole disconnect timeout. Keyed with the connection's id: a slot reused by a
  // new connection is left alone.
  struct Closing { uint32_t connectID; double deadline; };
  std::unordered_map<ENetPeer*, Closing> closing_;
  void resetLingering(double now);
  long halfOpenDropped_ = 0;
  std::function<ServerStatus()> status_;
  StatusLimiter statusLimiter_;
  double now_ = 0;
  size_t reservedSlots_ = 0;
  std::function<bool(uint32_t)> holdsSeat_;
  long connectsHeldOff_ = 0;
};

class EnetClientTransport : public ClientTransport {
 public:
  explicit EnetClientTransport(const ENetAddress& server);
  ~EnetClientTransport() override;

  void open(double now) override;
  void close() override;
  bool isOpen() const override { return host_ != nullptr; }
  PeerId server() const override { return connected_ ? 1 : 0; }
  void ping() override;
  void setSeatTag(uint32_t tag) override { seatTag_ = tag; }
  std::string serverAddress() const override { return addressText(server_); }

  bool poll(double now, TransportEvent& event) override;
  void send(PeerId peer, Channel channel, std::span<const uint8_t> bytes) override;
  void disconnect(PeerId peer, uint32_t reason, Close when) override;
  void flush() override;
  std::string address(PeerId) const override { return addressText(server_); }
  double roundTripMs(PeerId) const override { return peer_ ? peer_->roundTripTime : 0; }
  bool deliveredAll(PeerId) const override { return !peer_ || net::deliveredAll(peer_); }
  uint64_t bytesSent() const override { return closedSent_ + (host_ ? host_->totalSentData : 0); }
  uint64_t bytesReceived() const override { return closedReceived_ + (host_ ? host_->totalReceivedData : 0); }

 private:
  ENetAddress server_;
  HostPtr host_;
  ENetPeer* peer_ = nullptr;
  bool connected_ = false;
  uint32_t seatTag_ = 0;
  uint64_t closedSent_ = 0, closedReceived_ = 0;  // of connections already closed
};

}  // namespace sparring::net
