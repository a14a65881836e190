#pragma once
// The server's connections, below the game: who may talk to the match server.
//
// Every join is Hello -> Challenge -> Answer. The Hello must match the protocol, the
// game version and the content; the Answer must echo the Challenge's nonce (the peer
// receives at its address: nothing is reflected at a spoofed one) and, on a private
// server, complete the CPace run with a right tag (join_password.h); the server's own
// tag (Confirm) goes back at once. Only then does the game hear of the peer (Joined),
// and then of each message it sends.
//
// Defences, all keyed by what a host controls least: bans and the per-host cap at
// connect; a packet budget per peer; a handshake deadline; wrong passwords per host
// drawn from a small bucket that every Answer must pass (parallel connections share
// it, and one typo behind a NAT locks no one out). Time is passed in.
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "net/ban_list.h"
#include "net/host_log_limiter.h"
#include "net/join_password.h"
#include "net/messages.h"
#include "net/transport.h"

namespace sparring::net {

struct ConnectionOptions {
  std::string gameVersion;        // what a Hello must carry
  uint64_t contentHash = 0;
  std::optional<JoinSecret> secret;  // a private server's (join_password.h); none: an open server
  std::string banFile;            // empty: none
  double handshakeTimeout = 5.0;  // s from connect to a valid Answer (three legs, retried on a lossy link)
  double packetsPerSecond = 150;  // per peer, sustained (twice that in a burst); clients send ~31
  int maxPeersPerHost = 8;        // connections from one IP address, joined or joining
  int guessBurst = 5;             // wrong passwords a host may give at once...
  double guessSeconds = 10;       // ...and one more per this many seconds
};

struct ConnectionStats {
  long packets = 0, malformed = 0, outOfPlace = 0, rateLimited = 0;
  long handshakeTimeouts = 0, halfOpenDropped = 0, refused = 0, kicked = 0;
  long connectsHeldOff = 0;  // connects dropped while only the slots kept for returning players were free
  long wrongPasswords = 0, guessesRefused = 0, banned = 0, hostLimited = 0, badEchoes = 0;
};

struct ConnectionEvent {
  enum class Type { Joined, Message, Left } type = Type::Message;
  PeerId peer = 0;
  Hello hello;      // Joined: what the peer asked for
  Message message;  // Message
};

class ServerConnections {
 public:
  // Throws std::runtime_error for an unreadable ban list.
  ServerConnections(const Shape& shape, ConnectionOptions settings, LogLine log,
                    std::unique_ptr<ServerTransport> transport);
  ~ServerConnections();

  // Services the transport and the deadlines; what the game must hear queues for next().
  void update(double now);
  bool next(ConnectionEvent& event);

  void send(PeerId peer, Channel channel, const Message& m);
  void sendBytes(PeerId peer, Channel channel, std::span<const uint8_t> bytes);
  // Tells the peer why and closes after that; the game hears nothing more of it.
  void refuse(PeerId peer, Reason reason, const std::string& text);
  // Closes a joined peer at once; a Left event follows.
  void kick(PeerId peer, Reason reason, const std::string& why);
  // Tells a joined peer why and closes after that; a Left event follows.
  void dismiss(PeerId peer, Reason reason, const std::string& why);
  // Closes a joined peer at once without a word or a Left event (a stale connection replaced).
  void drop(PeerId peer);
  void flush() { if (transport_) transport_->flush(); }
  void shutdown(uint32_t reason);

  bool joined(PeerId peer) const;
  std::string address(PeerId peer) const;
  bool deliveredAll(PeerId peer) const { return !transport_ || transport_->deliveredAll(peer); }
  uint16_t port() const { return transport_ ? transport_->port() : 0; }
  void answerStatusQueries(std::function<ServerStatus()> status);
  long statusQueriesRefused() const { return transport_ ? transport_->statusQueriesRefused() : 0; }
  // ServerTransport::reserveSlots: the last slots kept for these seats' returning players.
  void reserveSlots(size_t slots, std::function<bool(uint32_t)> holdsSeat) {
    if (transport_) transport_->reserveSlots(slots, std::move(holdsSeat));
  }

  const ConnectionStats& stats() const { return stats_; }
  // Peers connected at the transport, joined or not (bounded by the transport's slots).
  size_t peerCount() const { return peers_.size(); }
  size_t guessTableSize() const { return guesses_.size(); }
  long logLinesHeldBack() const { return hostLog_.heldBack(); }
  // Re-reads the ban file and kicks joined peers it now bans (Left events follow) and
  // refuses joining ones. A bad file is logged and the old list kept; false then.
  bool reloadBans();

 private:
  struct Peer {
    enum class State { AwaitingHello, Challenged, Joined } state = State::AwaitingHello;
    double connectedAt = 0;
    std::string address, host;
    double tokens = 0, lastRefill = 0;  // packet budget
    long dropped = 0, malformed = 0;
    Hello hello;
    Nonce serverNonce{};
    std::optional<JoinPake> pake;  // a private server's side of this join, until the Answer
  };
  struct Guesses { double tokens = 0, at = 0; };

  void onConnect(PeerId p, double now);
  void onDisconnect(PeerId p, uint32_t reason);
  void onPacket(PeerId p, std::span<const uint8_t> bytes, double now);
  void onHello(PeerId p, Peer& peer, const Hello& hello);
  void onAnswer(PeerId p, Peer& peer, const Answer& answer, double now);
  bool takeGuess(const std::string& host, double now, double* waitSeconds);
  void dropLateHandshakes(double now);
  std::string who(PeerId p) const;
  std::string hostOf(PeerId p) const;

  Shape shape_;
  ConnectionOptions settings_;
  LogLine log_;
  HostLogLimiter hostLog_;  // lines about one remote host (refusals, drops): rate-limited per host
  double now_ = 0;          // of the last update, for the lines that have no time of their own
  std::unique_ptr<ServerTransport> transport_;
  std::map<PeerId, Peer> peers_;  // ordered: broadcasts go out in one order
  std::deque<ConnectionEvent> events_;
  BanList bans_;
  std::map<std::string, Guesses> guesses_;
  ConnectionStats stats_;
};

}  // namespace sparring::net
