#include "net/server_connections.h"

#include <algorithm>
#include <cmath>

#include "net/wire_text.h"

namespace sparring::net {
namespace {

constexpr size_t kMaxGuessHosts = 4096;  // hosts with a wrong guess remembered; full buckets go first

}  // namespace

ServerConnections::ServerConnections(const Shape& shape, ConnectionOptions settings, LogLine log,
                                     std::unique_ptr<ServerTransport> transport)
    : shape_(shape), settings_(std::move(settings)), log_(std::move(log)), hostLog_(log_), transport_(std::move(transport)) {
  if (!settings_.banFile.empty()) bans_ = BanList::load(settings_.banFile);
}

ServerConnections::~ServerConnections() = default;

void ServerConnections::answerStatusQueries(std::function<ServerStatus()> status) {
  if (transport_) transport_->answerStatusQueries(std::move(status));
}

bool ServerConnections::next(ConnectionEvent& event) {
  if (events_.empty()) return false;
  event = std::move(events_.front());
  events_.pop_front();
  return true;
}

void ServerConnections::update(double now) {
  if (!transport_) return;
  now_ = now;
  hostLog_.sweep(now);
  TransportEvent e;
  // Bounded, so that a flood cannot keep update() from returning.
  for (int i = 0; i < 4096 && transport_ && transport_->poll(now, e); ++i) {
    switch (e.type) {
      case TransportEvent::Type::Connect: onConnect(e.peer, now); break;
      case TransportEvent::Type::Disconnect: onDisconnect(e.peer, e.data); break;
      case TransportEvent::Type::Receive: onPacket(e.peer, e.bytes, now); break;
      case TransportEvent::Type::None: break;
    }
  }
  if (!transport_) return;
  stats_.halfOpenDropped = transport_->halfOpenDropped();
  stats_.connectsHeldOff = transport_->connectsHeldOff();
  dropLateHandshakes(now);
}

std::string ServerConnections::who(PeerId p) const {
  auto it = peers_.find(p);
  if (it == peers_.end()) return transport_ ? transport_->address(p) : "(gone)";
  const Peer& peer = it->second;
  // The address first, the name quoted after it: a name cannot pose as the address.
  return peer.hello.name.empty() ? peer.address : peer.address + " " + quotedForLog(peer.hello.name);
}

std::string ServerConnections::hostOf(PeerId p) const {
  auto it = peers_.find(p);
  return it != peers_.end() ? it->second.host : addressHost(transport_ ? transport_->address(p) : std::string());
}

std::string ServerConnections::address(PeerId p) const {
  auto it = peers_.find(p);
  return it == peers_.end() ? std::string("(gone)") : it->second.address;
}

bool ServerConnections::joined(PeerId p) const {
  auto it = peers_.find(p);
  return it != peers_.end() && it->second.state == Peer::State::Joined;
}

void ServerConnections::onConnect(PeerId p, double now) {
  Peer peer;
  peer.connectedAt = now;
  peer.address = transport_->address(p);
  peer.host = addressHost(peer.address);
  peer.tokens = settings_.packetsPerSecond;
  peer.lastRefill = now;
  const long fromHost = std::count_if(peers_.begin(), peers_.end(), [&](const auto& kv) { return kv.second.host == peer.host; });
  peers_[p] = peer;
  if (bans_.contains(peer.address)) {
    ++stats_.banned;
    return refuse(p, Reason::Banned, "this address is banned from the server");
  }
  if (fromHost >= settings_.maxPeersPerHost) {
    ++stats_.hostLimited;
    return refuse(p, Reason::MatchFull,
                  "too many connections from this address (at most " + std::to_string(settings_.maxPeersPerHost) + ")");
  }
}

void ServerConnections::onDisconnect(PeerId p, uint32_t) {
  auto it = peers_.find(p);
  if (it == peers_.end()) return;
  const bool wasJoined = it->second.state == Peer::State::Joined;
  peers_.erase(it);
  if (wasJoined) events_.push_back({ConnectionEvent::Type::Left, p, {}, {}});
}

void ServerConnections::onPacket(PeerId p, std::span<const uint8_t> bytes, double now) {
  ++stats_.packets;
  auto it = peers_.find(p);
  if (it == peers_.end()) return;
  Peer& peer = it->second;
  // Token bucket: packetsPerSecond sustained, two seconds' worth of burst.
  peer.tokens = std::min(2 * settings_.packetsPerSecond, peer.tokens + (now - peer.lastRefill) * settings_.packetsPerSecond);
  peer.lastRefill = now;
  if (peer.tokens < 1) {
    ++stats_.rateLimited;
    if (++peer.dropped > 5 * settings_.packetsPerSecond) {
      if (peer.state == Peer::State::Joined) kick(p, Reason::Flooding, "sent too many packets");
      else refuse(p, Reason::Flooding, "sent too many packets");
    }
    return;
  }
  peer.tokens -= 1;

  std::string error;
  auto message = decode(bytes, shape_, &error);
  if (!message) {
    ++stats_.malformed;
    if (peer.state != Peer::State::Joined) refuse(p, Reason::BadHandshake, "malformed handshake: " + error);
    else if (++peer.malformed > 50) kick(p, Reason::BadHandshake, "sent too many malformed packets (" + error + ")");
    return;
  }
  switch (peer.state) {
    case Peer::State::AwaitingHello:
      if (auto* hello = std::get_if<Hello>(&*message)) return onHello(p, peer, *hello);
      ++stats_.outOfPlace;
      return refuse(p, Reason::BadHandshake, "the first message must be a Hello");
    case Peer::State::Challenged:
      if (auto* answer = std::get_if<Answer>(&*message)) return onAnswer(p, peer, *answer, now);
      ++stats_.outOfPlace;
      return refuse(p, Reason::BadHandshake, "expected the answer to the challenge");
    case Peer::State::Joined:
      events_.push_back({ConnectionEvent::Type::Message, p, {}, std::move(*message)});
      return;
  }
}

void ServerConnections::onHello(PeerId p, Peer& peer, const Hello& hello) {
  if (hello.magic != kProtocolMagic || hello.protocol != kProtocolVersion)
    return refuse(p, Reason::ProtocolMismatch,
                  "this server speaks protocol " + std::to_string(kProtocolVersion) + ", the client " +
                      std::to_string(hello.protocol));
  if (hello.gameVersion != settings_.gameVersion)
    return refuse(p, Reason::GameMismatch,
                  "this server runs Sparring " + settings_.gameVersion + ", the client " + hello.gameVersion);
  if (hello.contentHash != settings_.contentHash)
    return refuse(p, Reason::ContentMismatch, "the scene or rules files differ from the server's");
  peer.hello = hello;
  peer.serverNonce = randomNonce();
  peer.state = Peer::State::Challenged;
  Challenge c;
  c.serverNonce = peer.serverNonce;
  if (settings_.secret) {
    c.password = true;
    c.salt = settings_.secret->salt;
    peer.pake.emplace(JoinPake::Side::Server, settings_.secret->key, hello.clientNonce, peer.serverNonce, hello.name);
    c.share = peer.pake->share();
  }
  send(p, kControlChannel, c);
}

bool ServerConnections::takeGuess(const std::string& host, double now, double* waitSeconds) {
  const double rate = 1 / settings_.guessSeconds, burst = settings_.guessBurst;
  // Hosts whose bucket is full again are forgotten once the table is large: every host
  // that answers gets an entry, right or wrong.
  if (guesses_.size() >= kMaxGuessHosts)
    std::erase_if(guesses_, [&](const auto& kv) { return kv.second.tokens + (now - kv.second.at) * rate >= burst; });
  auto [it, fresh] = guesses_.try_emplace(host, Guesses{burst, now});
  Guesses& g = it->second;
  g.tokens = std::min(burst, g.tokens + (now - g.at) * rate);
  g.at = now;
  if (g.tokens < 1) {
    *waitSeconds = (1 - g.tokens) / rate;
    return false;
  }
  return true;
}

void ServerConnections::onAnswer(PeerId p, Peer& peer, const Answer& answer, double now) {
  if (answer.serverNonce != peer.serverNonce) {
    ++stats_.badEchoes;
    return refuse(p, Reason::BadHandshake, "the answer does not echo the challenge");
  }
  if (settings_.secret) {
    // Every answer passes the host's bucket before it is checked: parallel connections
    // share it, and an empty bucket refuses right and wrong alike (no oracle).
    double wait = 0;
    if (!takeGuess(peer.host, now, &wait)) {
      ++stats_.guessesRefused;
      return refuse(p, Reason::WrongPassword,
                    "too many wrong passwords from this address: try again in " +
                        std::to_string(static_cast<int>(std::ceil(wait))) + " s");
    }
    // A share that is no group element is a guess too: it is as wrong as any.
    if (!peer.pake || !peer.pake->receive(answer.share) || !peer.pake->confirms(answer.tag)) {
      ++stats_.wrongPasswords;
      guesses_[peer.host].tokens -= 1;
      return refuse(p, Reason::WrongPassword, "wrong password");
    }
    send(p, kControlChannel, Confirm{peer.pake->tag()});
    peer.pake.reset();
  }
  peer.state = Peer::State::Joined;
  events_.push_back({ConnectionEvent::Type::Joined, p, peer.hello, {}});
}

void ServerConnections::send(PeerId p, Channel channel, const Message& m) {
  if (transport_) transport_->sendMessage(p, channel, m, shape_);
}

void ServerConnections::sendBytes(PeerId p, Channel channel, std::span<const uint8_t> bytes) {
  if (transport_) transport_->send(p, channel, bytes);
}

void ServerConnections::refuse(PeerId p, Reason reason, const std::string& text) {
  if (!transport_) return;
  ++stats_.refused;
  hostLog_.line(hostOf(p), "refused " + who(p) + ": " + text, now_);
  send(p, kControlChannel, Refuse{reason, text.substr(0, kMaxTextLength)});
  transport_->disconnect(p, static_cast<uint32_t>(reason), Transport::Close::AfterQueued);
  peers_.erase(p);
}

void ServerConnections::kick(PeerId p, Reason reason, const std::string& why) {
  if (!transport_) return;
  ++stats_.kicked;
  hostLog_.line(hostOf(p), "dropping " + who(p) + ": " + why, now_);
  const bool wasJoined = joined(p);
  peers_.erase(p);
  transport_->disconnect(p, static_cast<uint32_t>(reason), Transport::Close::Now);
  if (wasJoined) events_.push_back({ConnectionEvent::Type::Left, p, {}, {}});
}

void ServerConnections::dismiss(PeerId p, Reason reason, const std::string& why) {
  if (!transport_ || !joined(p)) return;
  log_("dismissing " + who(p) + ": " + why);
  send(p, kControlChannel, Refuse{reason, why.substr(0, kMaxTextLength)});
  transport_->disconnect(p, static_cast<uint32_t>(reason), Transport::Close::AfterQueued);
  peers_.erase(p);
  events_.push_back({ConnectionEvent::Type::Left, p, {}, {}});
}

void ServerConnections::drop(PeerId p) {
  peers_.erase(p);
  if (transport_) transport_->disconnect(p, static_cast<uint32_t>(Reason::None), Transport::Close::Now);
}

void ServerConnections::dropLateHandshakes(double now) {
  std::vector<PeerId> late;
  for (const auto& [p, peer] : peers_)
    if (peer.state != Peer::State::Joined && now - peer.connectedAt > settings_.handshakeTimeout) late.push_back(p);
  for (PeerId p : late) {
    ++stats_.handshakeTimeouts;
    hostLog_.line(hostOf(p), "dropping " + who(p) + ": no handshake within " + std::to_string(settings_.handshakeTimeout) + " s", now);
    peers_.erase(p);
    transport_->disconnect(p, static_cast<uint32_t>(Reason::HandshakeTimeout), Transport::Close::Now);
  }
}

bool ServerConnections::reloadBans() {
  if (settings_.banFile.empty()) return true;
  try {
    bans_ = BanList::load(settings_.banFile);
  } catch (const std::exception& e) {
    log_(std::string("keeping the old ban list: ") + e.what());
    return false;
  }
  log_("ban list reloaded: " + std::to_string(bans_.size()) + " address(es)");
  std::vector<PeerId> banned;
  for (const auto& [p, peer] : peers_)
    if (bans_.contains(peer.address)) banned.push_back(p);
  for (PeerId p : banned) {
    ++stats_.banned;
    if (joined(p)) kick(p, Reason::Banned, "banned");
    else refuse(p, Reason::Banned, "this address is banned from the server");
  }
  return true;
}

void ServerConnections::shutdown(uint32_t reason) {
  if (!transport_) return;
  transport_->shutdown(reason);
  transport_.reset();
  peers_.clear();
}

}  // namespace sparring::net
