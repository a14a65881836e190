#include "game/net/match_server.h"

#include <ctime>
#include <filesystem>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <random>
#include <sstream>

#include "net/enet_transport.h"

namespace sparring {
namespace {

constexpr int kMaxTicksAhead = 90;   // inputs further ahead than 3 s are junk
constexpr int kMaxCatchUpTicks = 3;  // per update; further behind, the schedule slips

double cpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

std::vector<double> readyTargets(const World& w, int c) {
  auto t = w.targets(c);
  return {t.begin(), t.end()};
}

}  // namespace

MatchServer::MatchServer(const Content& content, ServerOptions options, LogSink log,
                         std::unique_ptr<net::ServerTransport> transport)
    : options_(std::move(options)), log_(std::move(log)), contentHash_(content.hash),
      core_(content.scene, content.rules, Quantization::On), transport_(std::move(transport)) {
  if (!(options_.gameSpeed > 0 && options_.gameSpeed <= 10))
    throw std::invalid_argument("game speed must be in (0, 10], got " + std::to_string(options_.gameSpeed));
  // Two players, the spectators, and spare slots so that junk connects cannot take
  // the last free one while we wait to time them out.
  const size_t peers = 2 + options_.maxSpectators + 64;
  if (!transport_)
    transport_ = std::make_unique<net::EnetServerTransport>(options_.bindAddress, options_.port, peers,
                                                            options_.handshakeTimeout);
  transport_->answerStatusQueries([this] { return status(); });
  if (!options_.password.empty()) passwordKey_ = net::passwordKey(options_.password);
  if (!options_.banFile.empty()) bans_ = BanList::load(options_.banFile);
  std::random_device rd;
  tokenSeed_ = (static_cast<uint64_t>(rd()) << 32) ^ rd();
  for (int c = 0; c < 2; ++c) slots_[c].held = readyTargets(core_.world(), c);
  char speed[32];
  std::snprintf(speed, sizeof speed, "%g", options_.gameSpeed);
  log_("listening on UDP port " + std::to_string(port()) + " (game " + gameVersion() + ", protocol " +
       std::to_string(net::kProtocolVersion) + ", speed " + speed + ")");
}

MatchServer::~MatchServer() { shutdown(); }

uint16_t MatchServer::port() const { return transport_ ? transport_->port() : 0; }

bool MatchServer::finished() const {
  if (options_.matches <= 0 || static_cast<int>(results_.size()) < options_.matches) return false;
  if (lastNow_ - endedAt_ >= kResultDeliverySeconds) return true;
  for (const auto& [p, peer] : peers_)
    if (peer.state != Peer::State::Handshake && !transport_->deliveredAll(p)) return false;
  return true;
}

void MatchServer::shutdown() {
  if (!transport_) return;
  transport_->shutdown(static_cast<uint32_t>(net::Reason::ServerShutdown));
  transport_.reset();
  peers_.clear();
}

int MatchServer::playersConnected() const {
  return (slots_[0].peer ? 1 : 0) + (slots_[1].peer ? 1 : 0);
}

int MatchServer::spectators() const {
  int n = 0;
  for (const auto& [p, peer] : peers_) n += peer.state == Peer::State::Spectator;
  return n;
}

std::string MatchServer::who(net::PeerId p) const {
  auto it = peers_.find(p);
  if (it == peers_.end()) return transport_->address(p);
  const Peer& peer = it->second;
  std::string s = peer.address;
  if (!peer.name.empty()) s = "'" + peer.name + "' (" + s + ")";
  if (peer.slot >= 0) s = (peer.slot == 0 ? "red " : "blue ") + s;
  return s;
}

void MatchServer::update(double now) {
  if (!transport_) return;
  lastNow_ = now;
  service(now);
  dropStalePeers(now);
  if (phase_ == net::Phase::Running) runTicks(now);
  // After the end, keep sending the final state at the tick rate: on a lossy link the
  // unreliable snapshots tell the result even while the reliable MatchOver is retried.
  if (phase_ == net::Phase::Over && now < overUntil_ && now >= nextTickAt_) {
    broadcastSnapshot();
    nextTickAt_ = now + core_.tickSeconds() / options_.gameSpeed;
  }
  if (phase_ == net::Phase::Over && now >= overUntil_) {
    phase_ = net::Phase::Lobby;
    core_.rematch();
    for (int c = 0; c < 2; ++c) {
      Slot& s = slots_[c];
      if (!s.peer) s = Slot{};  // a slot whose player left during the match is free again
      s.ready = false;
      s.inputs.clear();
      s.plan = {};
      s.newestInput = 0;
      s.held = readyTargets(core_.world(), c);
    }
    broadcastLobby();
  }
  transport_->flush();
}

void MatchServer::service(double now) {
  net::TransportEvent e;
  // Bounded, so that a flood cannot keep update() from returning.
  for (int i = 0; i < 4096 && transport_ && transport_->poll(now, e); ++i) {
    switch (e.type) {
      case net::TransportEvent::Type::Connect: onConnect(e.peer, now); break;
      case net::TransportEvent::Type::Disconnect: onDisconnect(e.peer, now); break;
      case net::TransportEvent::Type::Receive: onPacket(e.peer, e.bytes, now); break;
      case net::TransportEvent::Type::None: break;
    }
  }
  stats_.halfOpenDropped = transport_->halfOpenDropped();
}

void MatchServer::onConnect(net::PeerId p, double now) {
  Peer peer;
  peer.connectedAt = now;
  peer.address = transport_->address(p);
  peer.tokens = options_.packetsPerSecond;
  peer.lastRefill = now;
  peers_[p] = peer;
  if (bans_.contains(peer.address)) {
    ++stats_.banned;
    refuse(p, net::Reason::Banned, "this address is banned from the server");
  }
}

bool MatchServer::reloadBans() {
  if (options_.banFile.empty()) return true;
  try {
    bans_ = BanList::load(options_.banFile);
  } catch (const std::exception& e) {
    log_(std::string("keeping the old ban list: ") + e.what());
    return false;
  }
  log_("ban list reloaded: " + std::to_string(bans_.size()) + " address(es)");
  std::vector<net::PeerId> now;
  for (const auto& [p, peer] : peers_)
    if (bans_.contains(peer.address)) now.push_back(p);
  for (net::PeerId p : now) {
    ++stats_.banned;
    kick(p, net::Reason::Banned, "banned");
  }
  return true;
}

void MatchServer::onDisconnect(net::PeerId p, double now) {
  auto it = peers_.find(p);
  if (it == peers_.end()) return;
  const Peer peer = it->second;
  peers_.erase(it);
  if (peer.state == Peer::State::Handshake) return;
  log_(std::string(peer.state == Peer::State::Player ? "player " : "spectator ") + (peer.name.empty() ? peer.address : "'" + peer.name + "' (" + peer.address + ")") + " left");
  if (peer.slot < 0) return;
  Slot& s = slots_[peer.slot];
  s.peer = 0;
  s.ready = false;
  if (phase_ == net::Phase::Running) {
    s.disconnectedAt = now;
    log_("holding the " + std::string(peer.slot == 0 ? "red" : "blue") + " slot for " +
         std::to_string(static_cast<int>(options_.reconnectGrace)) + " s for a reconnect");
  } else {
    s = Slot{};
    s.held = readyTargets(core_.world(), peer.slot);
  }
  broadcastLobby();
}

void MatchServer::onPacket(net::PeerId p, std::span<const uint8_t> bytes, double now) {
  ++stats_.packets;
  auto it = peers_.find(p);
  if (it == peers_.end()) return;
  Peer& peer = it->second;
  // Token bucket: packetsPerSecond sustained, two seconds' worth of burst.
  peer.tokens = std::min(2 * options_.packetsPerSecond, peer.tokens + (now - peer.lastRefill) * options_.packetsPerSecond);
  peer.lastRefill = now;
  if (peer.tokens < 1) {
    ++stats_.rateLimited;
    if (++peer.dropped > 5 * options_.packetsPerSecond) kick(p, net::Reason::Flooding, "sent too many packets");
    return;
  }
  peer.tokens -= 1;

  std::string error;
  auto message = net::decode(bytes, core_.shape(), &error);
  if (!message) {
    ++stats_.malformed;
    if (peer.state == Peer::State::Handshake) {
      refuse(p, net::Reason::BadHandshake, "malformed handshake: " + error);
    } else if (++peer.malformed > 50) {
      kick(p, net::Reason::BadHandshake, "sent too many malformed packets (" + error + ")");
    }
    return;
  }
  if (peer.state == Peer::State::Handshake) {
    if (auto* hello = std::get_if<net::Hello>(&*message); hello && !peer.challenged) {
      onHello(p, peer, *hello, now);
    } else if (auto* answer = std::get_if<net::Answer>(&*message); answer && peer.challenged) {
      onAnswer(p, peer, *answer, now);
    } else {
      ++stats_.unexpected;
      refuse(p, net::Reason::BadHandshake, peer.challenged ? "expected the answer to the password challenge" : "the first message must be a Hello");
    }
    return;
  }
  if (peer.state != Peer::State::Player) {
    ++stats_.unexpected;  // spectators only listen
    return;
  }
  Slot& slot = slots_[peer.slot];
  if (auto* ready = std::get_if<net::Ready>(&*message)) {
    if (phase_ != net::Phase::Lobby) return;
    slot.ready = ready->ready;
    log_(who(p) + (slot.ready ? " is ready" : " is not ready"));
    broadcastLobby();
    if (slots_[0].ready && slots_[1].ready && slots_[0].peer && slots_[1].peer) startMatch(now);
  } else if (auto* input = std::get_if<net::Input>(&*message)) {
    if (phase_ == net::Phase::Running) onInput(slot, *input);
  } else {
    ++stats_.unexpected;
  }
}

void MatchServer::onAnswer(net::PeerId p, Peer& peer, const net::Answer& answer, double now) {
  const net::Hello hello = *peer.challenged;
  const std::string host = net::addressHost(peer.address);
  if (!net::proofMatches(*passwordKey_, peer.nonce, hello.name, answer.proof)) {
    ++stats_.wrongPasswords;
    WrongTries& w = wrongTries_[host];
    w.until = now + std::min(30.0, std::ldexp(1.0, w.count++));
    if (wrongTries_.size() > 4096) std::erase_if(wrongTries_, [&](const auto& kv) { return kv.second.until < now; });
    return refuse(p, net::Reason::WrongPassword, "wrong password");
  }
  wrongTries_.erase(host);
  peer.provedPassword = true;
  peer.challenged.reset();
  onHello(p, peer, hello, now);
}

void MatchServer::onHello(net::PeerId p, Peer& peer, const net::Hello& hello, double now) {
  if (hello.magic != net::kProtocolMagic || hello.protocol != net::kProtocolVersion) {
    return refuse(p, net::Reason::ProtocolMismatch,
                  "this server speaks protocol " + std::to_string(net::kProtocolVersion) + ", the client " +
                      std::to_string(hello.protocol));
  }
  if (hello.gameVersion != gameVersion())
    return refuse(p, net::Reason::GameMismatch,
                  "this server runs Sparring " + std::string(gameVersion()) + ", the client " + hello.gameVersion);
  if (hello.contentHash != contentHash_)
    return refuse(p, net::Reason::ContentMismatch, "the scene or rules files differ from the server's");
  if (passwordKey_ && !peer.provedPassword) {
    const std::string host = net::addressHost(peer.address);
    if (auto w = wrongTries_.find(host); w != wrongTries_.end() && now < w->second.until)
      return refuse(p, net::Reason::WrongPassword,
                    "too many wrong passwords from this address: try again in " + std::to_string(static_cast<int>(std::ceil(w->second.until - now))) + " s");
    peer.challenged = hello;
    peer.nonce = net::randomNonce();
    send(p, net::kControlChannel, net::Challenge{peer.nonce});
    return;
  }
  peer.name = hello.name.empty() ? "player" : hello.name;

  int slot = -1;
  if (hello.role == net::Role::Player) {
    for (int c = 0; c < 2 && slot < 0; ++c)  // reconnect to the slot this token owns
      if (hello.reconnectToken && slots_[c].occupied && slots_[c].token == hello.reconnectToken) slot = c;
    // The player may be back before we noticed its old connection die: the token wins.
    if (slot >= 0 && slots_[slot].peer && slots_[slot].peer != p) {
      const net::PeerId stale = slots_[slot].peer;
      log_("replacing the stale connection of " + who(stale));
      peers_.erase(stale);
      slots_[slot].peer = 0;
      transport_->disconnect(stale, static_cast<uint32_t>(net::Reason::None), net::Transport::Close::Now);
    }
    // Between matches a free seat is anyone's; a player of the last match who lost the
    // link near its end gets its own seat back if it is free (it was a spectator before).
    if (slot < 0 && phase_ != net::Phase::Running) {
      for (int c = 0; c < 2 && slot < 0; ++c)
        if (hello.reconnectToken && hello.reconnectToken == lastMatchTokens_[c] && !slots_[c].occupied) slot = c;
      for (int c = 0; c < 2 && slot < 0; ++c)
        if (!slots_[c].occupied) slot = c;
    }
  }
  if (slot < 0 && spectators() >= options_.maxSpectators)
    return refuse(p, net::Reason::MatchFull,
                  hello.role == net::Role::Player ? "both player slots are taken and the spectator seats are full"
                                                  : "the spectator seats are full");
  net::Welcome w;
  w.slot = slot;
  w.gameSpeed = options_.gameSpeed;
  w.tickHz = static_cast<uint16_t>(core_.tickHz());
  w.inputDelayTicks = static_cast<uint16_t>(options_.inputDelayTicks);
  w.serverName = options_.name.substr(0, net::kMaxNameLength);
  if (slot >= 0) {
    Slot& s = slots_[slot];
    const bool reconnect = s.occupied;
    if (!reconnect) {
      std::mt19937_64 rng(tokenSeed_ ^ (static_cast<uint64_t>(slot) << 40) ^ static_cast<uint64_t>(results_.size()));
      tokenSeed_ = rng();
      s.token = rng() | 1;
      s.name = peer.name;
      s.ready = false;
    }
    s.occupied = true;
    s.peer = p;
    peer.state = Peer::State::Player;
    peer.slot = slot;
    w.token = s.token;
    log_(who(p) + (reconnect ? " reconnected" : " joined"));
  } else {
    peer.state = Peer::State::Spectator;
    log_(who(p) + " joined as a spectator" + (hello.role == net::Role::Player ? " (the player slots are taken)" : ""));
  }
  send(p, net::kControlChannel, w);
  // A player of the last match who lost the link near its end still learns the result.
  if (lastOver_ && phase_ != net::Phase::Running && hello.reconnectToken &&
      (hello.reconnectToken == lastMatchTokens_[0] || hello.reconnectToken == lastMatchTokens_[1]))
    send(p, net::kControlChannel, *lastOver_);
  broadcastLobby();
}

void MatchServer::onInput(Slot& slot, const net::Input& input) {
  const uint32_t now = core_.tickCount();
  const uint64_t last = static_cast<uint64_t>(input.firstTick) + input.actions.size() - 1;
  if (last > static_cast<uint64_t>(now) + kMaxTicksAhead) {
    ++stats_.inputsFuture;
    return;
  }
  for (size_t i = 0; i < input.actions.size(); ++i) {
    const uint32_t t = input.firstTick + static_cast<uint32_t>(i);
    if (t < now) {
      if (i + 1 == input.actions.size()) ++stats_.inputsStale;  // the newest is already late; older ones are redundancy
      continue;
    }
    auto [it, inserted] = slot.inputs.emplace(t, input.actions[i]);
    if (!inserted) {
      if (it->second != input.actions[i]) ++stats_.inputsConflicting;  // the first one stands: nothing is applied twice
      else if (i + 1 == input.actions.size()) ++stats_.inputsDuplicate;
    }
    slot.newestInput = std::max(slot.newestInput, t);
  }
  if (input.plan.present && (!slot.plan.present || input.plan.tick > slot.plan.tick) && input.plan.tick <= last)
    slot.plan = input.plan;
}

void MatchServer::send(net::PeerId p, net::Channel ch, const net::Message& m) {
  transport_->sendMessage(p, ch, m, core_.shape());
}

void MatchServer::refuse(net::PeerId p, net::Reason reason, const std::string& text) {
  ++stats_.refused;
  log_("refused " + who(p) + ": " + text);
  send(p, net::kControlChannel, net::Refuse{reason, text.substr(0, net::kMaxTextLength)});
  transport_->disconnect(p, static_cast<uint32_t>(reason), net::Transport::Close::AfterQueued);
  peers_.erase(p);
}

void MatchServer::kick(net::PeerId p, net::Reason reason, const std::string& why) {
  ++stats_.kicked;
  log_("dropping " + who(p) + ": " + why);
  if (peers_.count(p)) onDisconnect(p, lastNow_);  // frees or holds the slot, as a leave would
  transport_->disconnect(p, static_cast<uint32_t>(reason), net::Transport::Close::Now);
}

void MatchServer::dropStalePeers(double now) {
  // Connected at the ENet level but silent in our handshake.
  std::vector<net::PeerId> late;
  for (auto& [p, peer] : peers_)
    if (peer.state == Peer::State::Handshake && now - peer.connectedAt > options_.handshakeTimeout) late.push_back(p);
  for (net::PeerId p : late) {
    ++stats_.handshakeTimeouts;
    log_("dropping " + who(p) + ": no handshake within " + std::to_string(options_.handshakeTimeout) + " s");
    peers_.erase(p);
    transport_->disconnect(p, static_cast<uint32_t>(net::Reason::HandshakeTimeout), net::Transport::Close::Now);
  }
  // Players who did not come back in time forfeit.
  if (phase_ == net::Phase::Running)
    for (int c = 0; c < 2; ++c)
      if (slots_[c].occupied && !slots_[c].peer && now - slots_[c].disconnectedAt > options_.reconnectGrace) {
        log_(std::string(c == 0 ? "red" : "blue") + " did not reconnect in time and forfeits");
        endMatch(now, true, 1 - c);
        return;
      }
}

void MatchServer::startMatch(double now) {
  core_.rematch();
  applied_.clear();
  for (int c = 0; c < 2; ++c) {
    slots_[c].inputs.clear();
    slots_[c].plan = {};
    slots_[c].newestInput = 0;
    slots_[c].held = readyTargets(core_.world(), c);
  }
  if (!options_.replayDir.empty()) replay_.begin(core_, contentHash_);
  phase_ = net::Phase::Running;
  startAt_ = now + options_.countdown;
  nextTickAt_ = now;
  log_("match " + std::to_string(results_.size() + 1) + " starts: red '" + slots_[0].name + "' vs blue '" +
       slots_[1].name + "'");
  broadcastLobby();
  broadcastSnapshot();  // tick 0, so the clients start planning
}

void MatchServer::runTicks(double now) {
  const double wallPerTick = core_.tickSeconds() / options_.gameSpeed;
  if (now < startAt_) {  // countdown: repeat the first snapshot at the tick rate
    if (now >= nextTickAt_) {
      broadcastSnapshot();
      nextTickAt_ = std::max(nextTickAt_ + wallPerTick, now);
    }
    if (nextTickAt_ > startAt_) nextTickAt_ = startAt_;
    return;
  }
  int done = 0;
  while (phase_ == net::Phase::Running && now >= nextTickAt_ && done < kMaxCatchUpTicks) {
    simulateTick();
    nextTickAt_ += wallPerTick;
    ++done;
  }
  if (now - nextTickAt_ > 10 * wallPerTick) nextTickAt_ = now;  // overloaded: slip rather than spiral
}

void MatchServer::simulateTick() {
  const double cpu0 = cpuSeconds();
  const uint32_t t = core_.tickCount();
  AppliedTick record;
  record.tick = t;
  for (int c = 0; c < 2; ++c) {
    Slot& s = slots_[c];
    auto it = s.inputs.find(t);
    if (it != s.inputs.end()) {
      s.held = it->second;
      record.own[c] = true;
    } else {
      ++stats_.missingInputs[c];
    }
    s.slack = static_cast<int32_t>(static_cast<int64_t>(s.newestInput) - t);
    s.inputs.erase(s.inputs.begin(), s.inputs.upper_bound(t));
    if (options_.recordTicks) record.targets[c] = s.held;
  }
  core_.tick(slots_[0].held, slots_[1].held);
  replay_.add(core_, slots_[0].held, slots_[1].held);
  record.checksum = core_.checksum();
  ++stats_.ticks;
  if (options_.recordTicks) applied_.push_back(std::move(record));
  broadcastSnapshot();
  stats_.tickCpuSeconds.push_back(cpuSeconds() - cpu0);
  if (core_.match().over()) endMatch(lastNow_, false, -1);
}

void MatchServer::endMatch(double now, bool forfeit, int forfeitWinner) {
  MatchResult r;
  const Match& m = core_.match();
  r.forfeit = forfeit;
  r.outcome = forfeit ? MatchOutcome::Points : m.outcome();
  r.winner = forfeit ? forfeitWinner : m.winner();
  for (int c = 0; c < 2; ++c) {
    r.health[c] = m.health(c);
    r.landed[c] = m.punchesLanded(c);
  }
  r.ticks = core_.tickCount();
  r.finalChecksum = core_.checksum();
  results_.push_back(r);
  std::ostringstream text;
  text << "match " << results_.size() << " over after " << r.ticks << " ticks: ";
  if (r.winner < 0) text << "draw";
  else text << (r.winner == 0 ? "red '" : "blue '") << slots_[r.winner].name << "' wins";
  text << (forfeit ? " by forfeit" : std::string(" by ") + outcomeName(r.outcome)) << "; health " << r.health[0]
       << " : " << r.health[1] << ", punches " << r.landed[0] << " : " << r.landed[1];
  log_(text.str());
  if (replay_.recording()) writeReplay(forfeit);
  net::MatchOver over;
  over.status = core_.status();
  if (forfeit) {
    over.status.winner = forfeitWinner;
    over.status.outcome = static_cast<uint8_t>(MatchOutcome::Points);
  }
  over.forfeit = forfeit;
  over.text = text.str().substr(0, net::kMaxTextLength);
  for (auto& [p, peer] : peers_)
    if (peer.state != Peer::State::Handshake) send(p, net::kControlChannel, over);
  lastOver_ = over;
  for (int c = 0; c < 2; ++c) lastMatchTokens_[c] = slots_[c].token;
  phase_ = net::Phase::Over;
  endedAt_ = now;
  overUntil_ = now + options_.overDuration;
  broadcastLobby();
}

void MatchServer::writeReplay(bool forfeit) {
  replay_.finish(core_, forfeit);
  // Named by the wall clock, which only names files: matches of earlier runs stay.
  const std::time_t t = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&t));
  const std::string path = (std::filesystem::path(options_.replayDir) / ("match-" + std::string(stamp) + "-" + std::to_string(results_.size()) + ".replay")).string();
  try {
    std::filesystem::create_directories(options_.replayDir);
    saveReplay(replay_.replay(), path);
    replaysWritten_.push_back(path);
    log_("replay of match " + std::to_string(results_.size()) + ": " + path);
  } catch (const std::exception& e) {  // a full disk must not stop the server
    log_(std::string("cannot write the replay: ") + e.what());
  }
}

net::ServerStatus MatchServer::status() const {
  net::ServerStatus st;
  st.name = options_.name;
  st.gameVersion = gameVersion();
  st.phase = phase_;
  for (int c = 0; c < 2; ++c)
    if (slots_[c].occupied) st.players[c] = slots_[c].name.empty() ? "?" : slots_[c].name;
  st.spectators = static_cast<uint16_t>(spectators());
  st.maxSpectators = static_cast<uint16_t>(options_.maxSpectators);
  st.matchesPlayed = static_cast<uint16_t>(std::min<size_t>(results_.size(), 65535));
  st.round = phase_ == net::Phase::Running ? static_cast<uint8_t>(core_.status().round) : 0;
  return st;
}

void MatchServer::broadcastLobby() {
  net::LobbyStatus l;
  l.phase = phase_;
  for (int c = 0; c < 2; ++c) {
    l.occupied[c] = slots_[c].occupied;
    l.connected[c] = slots_[c].peer != 0;
    l.ready[c] = slots_[c].ready;
    l.names[c] = slots_[c].name;
  }
  l.spectators = static_cast<uint16_t>(spectators());
  l.matchesPlayed = static_cast<uint16_t>(std::min<size_t>(results_.size(), 65535));
  for (auto& [p, peer] : peers_)
    if (peer.state != Peer::State::Handshake) send(p, net::kControlChannel, l);
}

void MatchServer::broadcastSnapshot() {
  net::Snapshot s;
  // The match being played, or (after its end) the one just finished.
  s.match = static_cast<uint16_t>((results_.size() - (phase_ == net::Phase::Over ? 1 : 0)) & 0xffff);
  s.tick = core_.tickCount();
  s.phase = phase_;
  s.status = core_.status();
  for (int c = 0; c < 2; ++c) {
    s.newestInput[c] = slots_[c].newestInput;
    s.inputSlack[c] = slots_[c].slack;
    s.plans[c] = slots_[c].plan;
  }
  s.state = core_.state();
  s.checksum = core_.checksum();
  const std::vector<uint8_t> bytes = net::encode(s, core_.shape());
  for (auto& [p, peer] : peers_) {
    if (peer.state == Peer::State::Handshake) continue;
    transport_->send(p, net::kSnapshotChannel, bytes);
    ++stats_.snapshotsSent;
    stats_.snapshotBytes += static_cast<long>(bytes.size());
  }
}

}  // namespace sparring
