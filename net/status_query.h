#pragma once
// The status query: one UDP datagram to a server's game port, answered outside ENet's
// connections, so that the client's LAN list and scripts (sparring-server --status)
// learn a server's name, version, seats and match state without joining.
//
// Hostile input: a query is exactly kStatusQueryBytes (padded), and an answer is never
// longer, so the server cannot be used to amplify a spoofed flood; the server also
// rate-limits answers per address and in total (StatusLimiter). A client accepts only
// an answer that echoes its query's nonce.
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "net/address.h"
#include "net/messages.h"

namespace sparring::net {

constexpr size_t kStatusQueryBytes = 200;

struct ServerStatus {
  std::string name;
  std::string gameVersion;
  uint16_t protocol = kProtocolVersion;
  Phase phase = Phase::Lobby;
  std::string players[2];          // empty: a free seat
  uint16_t spectators = 0, maxSpectators = 0;
  uint16_t matchesPlayed = 0;
  uint8_t round = 0;               // while a match runs
};

std::vector<uint8_t> encodeStatusQuery(uint32_t nonce);
// The query's nonce, or nullopt when `datagram` is not a status query.
std::optional<uint32_t> decodeStatusQuery(std::span<const uint8_t> datagram);
// True when the datagram starts like a status query or answer (it is ours, not ENet's).
bool looksLikeStatusDatagram(std::span<const uint8_t> datagram);

// The answer; names are cut so that it fits in kStatusQueryBytes.
std::vector<uint8_t> encodeStatus(const ServerStatus& status, uint32_t nonce);
// The status if `datagram` answers the query with this nonce; else nullopt and why.
std::optional<ServerStatus> decodeStatus(std::span<const uint8_t> datagram, uint32_t nonce, std::string* error = nullptr);

// Answers per source address (a token bucket each, forgetting idle ones) and in total.
class StatusLimiter {
 public:
  StatusLimiter(double perAddressPerSecond = 2, double totalPerSecond = 50, size_t maxAddresses = 1024);
  bool allow(uint32_t host, double now);
  long refused() const { return refused_; }
  long sweeps() const { return sweeps_; }   // scans of the full table for idle addresses
  size_t addresses() const { return buckets_.size(); }

 private:
  struct Bucket { double tokens, at; };
  bool take(Bucket& b, double rate, double burst, double now);
  double perAddress_, total_;
  size_t maxAddresses_;
  std::map<uint32_t, Bucket> buckets_;
  Bucket all_;
  long refused_ = 0, sweeps_ = 0;
  double lastSweep_ = -1e300;
};

// One line for people: "NAME (game V, protocol P): lobby, red ANN, blue free, 0/8 spectators, 3 matches".
std::string statusSummary(const ServerStatus& status);

struct FoundServer {
  std::string address;             // host:port the answer came from
  ServerStatus status;
  double pingMs = 0;
};

// A LAN answering with more servers than this is junk beyond them.
constexpr size_t kMaxFoundServers = 256;

// Sends one query to each of `to` (servers, or kBroadcastHost for the local network) and collects the answers that arrive within `seconds`, one per address, at most kMaxFoundServers.
// Throws std::runtime_error if no UDP socket can be made or no query could be sent.
// Throws std::invalid_argument for an address that does not resolve.
std::vector<FoundServer> queryServers(std::span<const HostPort> to, double seconds);
inline std::vector<FoundServer> queryServers(const HostPort& to, double seconds) { return queryServers(std::span(&to, 1), seconds); }

}  // namespace sparring::net
