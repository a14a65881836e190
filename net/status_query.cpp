#include "net/status_query.h"

#include <chrono>
#include <cstring>
#include <random>
#include <stdexcept>

#include "net/enet_host.h"
#include "net/stream.h"

namespace sparring::net {
namespace {

constexpr uint8_t kQueryMagic[8] = {'S', 'P', 'R', 'G', '-', 'Q', 'R', 'Y'};
constexpr uint8_t kAnswerMagic[8] = {'S', 'P', 'R', 'G', '-', 'S', 'T', 'S'};
constexpr uint16_t kStatusFormat = 1;

bool startsWith(std::span<const uint8_t> d, const uint8_t (&magic)[8]) {
  return d.size() >= 8 && std::memcmp(d.data(), magic, 8) == 0;
}

template <class S>
bool serialize(S& s, ServerStatus& m) {
  uint8_t phase = static_cast<uint8_t>(m.phase);
  if (!serializeString(s, m.name, kMaxNameLength) || !serializeString(s, m.gameVersion, kMaxNameLength) ||
      !serializeUint(s, m.protocol) || !serializeUint(s, phase, 2))
    return false;
  m.phase = static_cast<Phase>(phase);
  for (auto& p : m.players)
    if (!serializeString(s, p, kMaxNameLength)) return false;
  return serializeUint(s, m.spectators) && serializeUint(s, m.maxSpectators) && serializeUint(s, m.matchesPlayed) &&
         serializeUint(s, m.round);
}

std::string cut(const std::string& s) { return s.size() > kMaxNameLength ? s.substr(0, kMaxNameLength) : s; }

}  // namespace

std::vector<uint8_t> encodeStatusQuery(uint32_t nonce) {
  WriteStream w;
  std::vector<uint8_t>& d = w.data();
  d.assign(kQueryMagic, kQueryMagic + 8);
  uint16_t format = kStatusFormat;
  serializeUint(w, format);
  serializeUint(w, nonce);
  d.resize(kStatusQueryBytes, 0);
  return d;
}

std::optional<uint32_t> decodeStatusQuery(std::span<const uint8_t> datagram) {
  if (datagram.size() != kStatusQueryBytes || !startsWith(datagram, kQueryMagic)) return std::nullopt;
  ReadStream r(datagram.subspan(8));
  uint16_t format = 0;
  uint32_t nonce = 0;
  if (!serializeUint(r, format) || format != kStatusFormat || !serializeUint(r, nonce)) return std::nullopt;
  return nonce;
}

bool looksLikeStatusDatagram(std::span<const uint8_t> d) { return startsWith(d, kQueryMagic) || startsWith(d, kAnswerMagic); }

std::vector<uint8_t> encodeStatus(const ServerStatus& status, uint32_t nonce) {
  ServerStatus s = status;
  s.name = cut(s.name), s.gameVersion = cut(s.gameVersion);
  for (auto& p : s.players) p = cut(p);
  WriteStream w;
  w.data().assign(kAnswerMagic, kAnswerMagic + 8);
  uint16_t format = kStatusFormat;
  serializeUint(w, format);
  serializeUint(w, nonce);
  serialize(w, s);
  return w.data();  // at most 8 + 2 + 4 + 4 x (1 + 32) + 2 + 1 + 3 x 2 + 1 = 156 bytes: under kStatusQueryBytes
}

std::optional<ServerStatus> decodeStatus(std::span<const uint8_t> datagram, uint32_t nonce, std::string* error) {
  auto fail = [&](const char* why) -> std::optional<ServerStatus> {
    if (error) *error = why;
    return std::nullopt;
  };
  if (!startsWith(datagram, kAnswerMagic)) return fail("not a status answer");
  if (datagram.size() > kStatusQueryBytes) return fail("longer than any status answer");
  ReadStream r(datagram.subspan(8));
  uint16_t format = 0;
  uint32_t echoed = 0;
  if (!serializeUint(r, format) || format != kStatusFormat) return fail("a status format this client does not read");
  if (!serializeUint(r, echoed) || echoed != nonce) return fail("answers another query");
  ServerStatus s;
  if (!serialize(r, s) || !r.atEnd()) return fail("malformed status answer");
  return s;
}

StatusLimiter::StatusLimiter(double perAddressPerSecond, double totalPerSecond, size_t maxAddresses)
    : perAddress_(perAddressPerSecond), total_(totalPerSecond), maxAddresses_(maxAddresses), all_{totalPerSecond, 0} {}

bool StatusLimiter::take(Bucket& b, double rate, double burst, double now) {
  b.tokens = std::min(burst, b.tokens + std::max(0.0, now - b.at) * rate);
  b.at = now;
  if (b.tokens < 1) return false;
  b.tokens -= 1;
  return true;
}

bool StatusLimiter::allow(uint32_t host, double now) {
  auto it = buckets_.find(host);
  if (it == buckets_.end()) {
    // Forget addresses whose buckets are full again; refuse newcomers while the table is full.
    // At most one sweep a second: a flood of new addresses must not buy a full scan each.
    if (buckets_.size() >= maxAddresses_ && now - lastSweep_ >= 1) {
      lastSweep_ = now;
      ++sweeps_;
      std::erase_if(buckets_, [&](const auto& kv) { return kv.second.tokens + (now - kv.second.at) * perAddress_ >= 2 * perAddress_; });
    }
    if (buckets_.size() >= maxAddresses_) return ++refused_, false;
    it = buckets_.emplace(host, Bucket{2 * perAddress_, now}).first;
  }
  if (!take(it->second, perAddress_, 2 * perAddress_, now) || !take(all_, total_, total_, now)) return ++refused_, false;
  return true;
}

std::string statusSummary(const ServerStatus& s) {
  const char* phase = s.phase == Phase::Lobby ? "lobby" : s.phase == Phase::Running ? "playing" : "match over";
  std::string out = s.name + " (game " + s.gameVersion + ", protocol " + std::to_string(s.protocol) + "): " + phase;
  if (s.phase == Phase::Running && s.round) out += " round " + std::to_string(s.round);
  const char* side[2] = {"red", "blue"};
  for (int c = 0; c < 2; ++c) out += std::string(", ") + side[c] + " " + (s.players[c].empty() ? "free" : s.players[c]);
  out += ", " + std::to_string(s.spectators) + "/" + std::to_string(s.maxSpectators) + " spectators, " +
         std::to_string(s.matchesPlayed) + " matches played";
  return out;
}

std::vector<FoundServer> queryServers(std::span<const HostPort> targets, double seconds) {
  ensureEnet();
  std::vector<ENetAddress> to;
  for (const HostPort& t : targets) to.push_back(parseAddress(t.text(), t.port));
  ENetSocket socket = enet_socket_create(ENET_SOCKET_TYPE_DATAGRAM);
  if (socket == ENET_SOCKET_NULL) throw std::runtime_error("cannot create a UDP socket for the status query");
  struct Closer {
    ENetSocket s;
    ~Closer() { enet_socket_destroy(s); }
  } closer{socket};
  enet_socket_set_option(socket, ENET_SOCKOPT_NONBLOCK, 1);
  enet_socket_set_option(socket, ENET_SOCKOPT_BROADCAST, 1);
  const uint32_t nonce = std::random_device{}();
  std::vector<uint8_t> query = encodeStatusQuery(nonce);
  ENetBuffer out{query.data(), query.size()};
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  int sent = 0;
  for (const ENetAddress& a : to) sent += enet_socket_send(socket, &a, &out, 1) >= 0;  // a network without broadcast refuses one
  if (sent == 0) throw std::runtime_error("cannot send the status query to " + (to.empty() ? std::string("nobody") : addressText(to[0])));
  std::vector<FoundServer> found;
  uint8_t in[kStatusQueryBytes + 1];
  while (true) {
    const double left = seconds - std::chrono::duration<double>(Clock::now() - start).count();
    if (left <= 0) break;
    enet_uint32 wait = ENET_SOCKET_WAIT_RECEIVE;
    if (enet_socket_wait(socket, &wait, static_cast<enet_uint32>(left * 1000) + 1) < 0) break;
    if (!(wait & ENET_SOCKET_WAIT_RECEIVE)) continue;
    ENetAddress from;
    ENetBuffer buffer{in, sizeof in};
    const int n = enet_socket_receive(socket, &from, &buffer, 1);
    if (n <= 0) continue;
    auto status = decodeStatus(std::span<const uint8_t>(in, n), nonce);
    if (!status) continue;  // junk, or an answer to another query
    const std::string where = addressText(from);
    bool seen = false;
    for (const FoundServer& f : found) seen |= f.address == where;
    if (!seen && found.size() < kMaxFoundServers) found.push_back({where, *status, std::chrono::duration<double, std::milli>(Clock::now() - start).count()});
  }
  return found;
}

}  // namespace sparring::net
