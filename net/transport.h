#pragma once
// What the game's network logic needs of a link, and nothing of ENet: peers that
// connect, send and receive datagrams on the protocol's channels (control reliable
// and ordered, input and snapshots unreliable), and disconnect with a reason.
// MatchServer and NetPlayer speak only this, so they run the same over real UDP
// (enet_transport.h) and over an in-process simulated link in virtual time
// (sim_transport.h), where a whole match is fast and deterministic. Time is passed in.
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "net/address.h"
#include "net/messages.h"
#include "net/status_query.h"

namespace sparring::net {


// One line of a log (joins, leaves, refusals, problems).
using LogLine = std::function<void(const std::string&)>;

using PeerId = uint32_t;  // unique per connection for the transport's lifetime; 0 is none

struct TransportEvent {
  enum class Type { None, Connect, Disconnect, Receive } type = Type::None;
  PeerId peer = 0;
  uint32_t data = 0;            // Disconnect: the reason the other side gave (0: none, or the link timed out)
  std::vector<uint8_t> bytes;   // Receive
};

class Transport {
 public:
  virtual ~Transport() = default;
  // The next event due by `now`, if any; never blocks.
  virtual bool poll(double now, TransportEvent& event) = 0;
  virtual void send(PeerId peer, Channel channel, std::span<const uint8_t> bytes) = 0;
  enum class Close { AfterQueued, Now };
  // Ask the peer to close with this reason: after what is queued for it, or at once
  // (then no Disconnect event follows for it here).
  virtual void disconnect(PeerId peer, uint32_t reason, Close when) = 0;
  virtual void flush() = 0;
  virtual std::string address(PeerId peer) const = 0;
  virtual double roundTripMs(PeerId peer) const = 0;
  // True once the peer has every reliable packet queued for it.
  virtual bool deliveredAll(PeerId peer) const = 0;
  virtual uint64_t bytesSent() const = 0;
  virtual uint64_t bytesReceived() const = 0;

  // Encodes and queues one message.
  void sendMessage(PeerId peer, Channel channel, const Message& m, const Shape& shape) {
    const std::vector<uint8_t> bytes = encode(m, shape);
    send(peer, channel, bytes);
  }
};

// The server's end: accepts peers.
class ServerTransport : public Transport {
 public:
  virtual uint16_t port() const = 0;
  // Connections stuck below the game's handshake (ENet's half-open ones) dropped so far.
  virtual long halfOpenDropped() const { return 0; }
  // Tell every peer the reason, give the goodbyes a moment to go out, close.
  virtual void shutdown(uint32_t reason) = 0;
  // Answer status queries (status_query.h) with what `status` returns; transports
  // without unconnected datagrams (the simulated one) ignore it.
  virtual void answerStatusQueries(std::function<ServerStatus()> status) { (void)status; }
  // Status queries left unanswered by the rate limit so far.
  virtual long statusQueriesRefused() const { return 0; }
  // Keep the last `slots` connection slots for connects whose tag `holdsSeat` (seatTag()
  // of a seat's reconnect token), asked only while no more are free: a flood of connects
  // from many hosts then cannot keep a dropped player from taking its seat back.
  // Transports whose slots do not run out (the simulated one) ignore it.
  virtual void reserveSlots(size_t slots, std::function<bool(uint32_t tag)> holdsSeat) { (void)slots, (void)holdsSeat; }
  // Connects refused because only reserved slots were left.
  virtual long connectsHeldOff() const { return 0; }
};

// A client's end: one connection attempt at a time to one server.
class ClientTransport : public Transport {
 public:
  // Starts a fresh attempt (dropping any previous one); the peer is server() once
  // the Connect event came.
  virtual void open(double now) = 0;
  // Drops the connection without a word (the server notices by timeout).
  virtual void close() = 0;
  virtual bool isOpen() const = 0;
  virtual PeerId server() const = 0;
  // Ask for a round-trip measurement (ENet learns RTT only from acknowledged packets).
  virtual void ping() {}
  // The next attempts' connect carries this tag (seatTag() of the reconnect token; 0:
  // none), which may use a slot the server keeps for returning players.
  virtual void setSeatTag(uint32_t tag) { (void)tag; }
  virtual std::string serverAddress() const = 0;
};

// What a connect carries of a reconnect token, in the 32 bits ENet's connect has for
// data: never 0 (none).
inline uint32_t seatTag(uint64_t token) { return token ? static_cast<uint32_t>(token ^ (token >> 32)) | 1u : 0u; }

// How many connections a UDP server holds, and for how long one may stay half-open.
struct UdpLimits {
  size_t peers = 0;             // connections at once, in every state
  size_t peersPerHost = 0;      // of them from one IP address, half-open ones included
  double halfOpenSeconds = 2;   // an ENet connect not completed by then is reset
};

// Real UDP (ENet, enet_transport.h), made without the caller including ENet.
// The server's end on bindAddress:port (port 0: any free one); throws
// std::runtime_error naming the address if it cannot be bound.
std::unique_ptr<ServerTransport> listenUdp(const std::string& bindAddress, uint16_t port, const UdpLimits& limits);
// A client's end to "host[:port]"; throws std::invalid_argument if the address is bad.
std::unique_ptr<ClientTransport> connectUdp(const std::string& address, uint16_t defaultPort = kDefaultPort);

}  // namespace sparring::net
