#include "game/net/match_server.h"

#include <ctime>
#include <filesystem>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <random>
#include <sstream>

#include "net/join_password.h"
#include "net/wire_text.h"

namespace sparring {
namespace {

constexpr int kMaxTicksAhead = 90;   // inputs further ahead than 3 s are junk
constexpr int kMaxCatchUpTicks = 3;  // per update; further behind, the schedule slips
constexpr size_t kSlotsReservedForSeats = 2;  // connection slots only a seat's returning player may take
constexpr double kHalfOpenSeconds = 2.0;  // an ENet connect completes in one round trip; a retry or two fits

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

void ServerStats::addTickCpu(double seconds) {
  if (tickCpuSeconds.size() < kTickCpuSamples) {
    tickCpuSeconds.push_back(seconds);
    return;
  }
  tickCpuSeconds[tickCpuNext] = seconds;
  tickCpuNext = (tickCpuNext + 1) % kTickCpuSamples;
}

MatchServer::MatchServer(const Content& content, ServerOptions options, LogSink log,
                         std::unique_ptr<net::ServerTransport> transport)
    : options_(std::move(options)), log_(std::move(log)), contentHash_(content.hash),
      core_(content.scene, content.rules, Quantization::On) {
  if (!(options_.gameSpeed > 0 && options_.gameSpeed <= 10))
    throw std::invalid_argument("game speed must be in (0, 10], got " + std::to_string(options_.gameSpeed));
  // Two players, the spectators, and spare slots so that junk connects cannot take
  // the last free one while we wait to time them out.
  const size_t peers = 2 + options_.maxSpectators + 64;
  // One more per host than the game's cap, so that the connection past the cap is told why.
  if (!transport)
    transport = net::listenUdp(options_.bindAddress, options_.port,
                               {peers, static_cast<size_t>(options_.maxPeersPerHost) + 1, kHalfOpenSeconds});
  net::ConnectionOptions c;
  c.gameVersion = gameVersion();
  c.contentHash = contentHash_;
  if (options_.joinSecret) c.secret = options_.joinSecret;
  else if (!options_.password.empty()) c.secret = net::JoinSecret::derive(options_.password);
  privateMatch_ = c.secret.has_value();
  net::forgetPassword(options_.password);  // the connections keep this run's key, no one the password
  c.banFile = options_.banFile;
  c.handshakeTimeout = options_.handshakeTimeout;
  c.packetsPerSecond = options_.packetsPerSecond;
  c.maxPeersPerHost = options_.maxPeersPerHost;
  connections_ = std::make_unique<net::ServerConnections>(core_.shape(), c, log_, std::move(transport));
  connections_->answerStatusQueries([this] { return status(); });
  // Both seats' players: one whose link blipped may be back before we notice it left.
  connections_->reserveSlots(kSlotsReservedForSeats, [this](uint32_t tag) {
    return std::any_of(std::begin(slots_), std::end(slots_),
                       [&](const Slot& s) { return s.occupied && s.token && net::seatTag(s.token) == tag; });
  });
  for (int c = 0; c < 2; ++c) slots_[c].held = readyTargets(core_.world(), c);
  char speed[32];
  std::snprintf(speed, sizeof speed, "%g", options_.gameSpeed);
  log_("listening on UDP port " + std::to_string(port()) + " (game " + gameVersion() + ", protocol " +
       std::to_string(net::kProtocolVersion) + ", speed " + speed + ")");
}

MatchServer::~MatchServer() { shutdown(); }

uint16_t MatchServer::port() const { return connections_ ? connections_->port() : 0; }

bool MatchServer::finished() const {
  if (options_.matches <= 0 || static_cast<int>(results_.size()) < options_.matches) return false;
  if (lastNow_ - endedAt_ >= kResultDeliverySeconds) return true;
  for (const auto& [p, peer] : peers_)
    if (!connections_->deliveredAll(p)) return false;
  return true;
}

void MatchServer::shutdown() {
  if (!connections_) return;
  connections_->shutdown(static_cast<uint32_t>(net::Reason::ServerShutdown));
  connectionStats_ = connections_->stats();
  connections_.reset();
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
  if (it == peers_.end()) return connections_ ? connections_->address(p) : "(gone)";
  const Peer& peer = it->second;
  std::string s = peer.address;
  // The address first, the name quoted after it: a name cannot pose as the address.
  if (!peer.name.empty()) s += " " + net::quotedForLog(peer.name);
  if (peer.slot >= 0) s = (peer.slot == 0 ? "red " : "blue ") + s;
  return s;
}

void MatchServer::update(double now) {
  if (!connections_) return;
  lastNow_ = now;
  service(now);
  forfeitAbsentPlayers(now);
  dismissIdlePlayers(now);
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
      s.command = {};
      s.newestInput = 0;
      s.held = readyTargets(core_.world(), c);
    }
    seatWaitingPlayers();
    broadcastLobby();
  }
  connections_->flush();
}

void MatchServer::service(double now) {
  connections_->update(now);
  net::ConnectionEvent e;
  while (connections_ && connections_->next(e)) {
    switch (e.type) {
      case net::ConnectionEvent::Type::Joined: onJoined(e.peer, e.hello); break;
      case net::ConnectionEvent::Type::Left: onLeft(e.peer, now); break;
      case net::ConnectionEvent::Type::Message: onMessage(e.peer, e.message, now); break;
    }
  }
  if (connections_) connectionStats_ = connections_->stats();
}

bool MatchServer::reloadBans() {
  if (!connections_) return true;
  const bool ok = connections_->reloadBans();
  service(lastNow_);  // the kicked players' Left events
  return ok;
}

// A seat held by someone who never says Ready while the opponent waits is given up,
// so that one idle client (or one address holding both seats) cannot keep the ring.
void MatchServer::dismissIdlePlayers(double now) {
  bool dismissed = false;
  for (int c = 0; c < 2; ++c) {
    Slot& s = slots_[c];
    const Slot& other = slots_[1 - c];
    const bool idle = phase_ == net::Phase::Lobby && options_.lobbyTimeout > 0 && s.peer && !s.ready && other.peer && other.ready;
    if (!idle) {
      s.idleSince = -1;
      continue;
    }
    if (s.idleSince < 0) s.idleSince = now;
    if (now - s.idleSince < options_.lobbyTimeout) continue;
    const net::PeerId p = s.peer;
    s.idleSince = -1;
    connections_->dismiss(p, net::Reason::None,
                          "not ready within " + std::to_string(static_cast<int>(options_.lobbyTimeout)) +
                              " s while the opponent waited: the seat is free for someone else");
    dismissed = true;
  }
  if (dismissed) service(now);  // their Left events
}

void MatchServer::onLeft(net::PeerId p, double now) {
  auto it = peers_.find(p);
  if (it == peers_.end()) return;
  const Peer peer = it->second;
  peers_.erase(it);
  log_(std::string(peer.state == Peer::State::Player ? "player " : "spectator ") + (peer.name.empty() ? peer.address : peer.address + " " + net::quotedForLog(peer.name)) + " left");
  if (peer.slot < 0) return;
  Slot& s = slots_[peer.slot];
  if (s.peer != p) return;  // its slot was already taken back by a reconnect
  s.peer = 0;
  s.ready = false;
  if (phase_ == net::Phase::Running) {
    s.disconnectedAt = now;
    log_("holding the " + std::string(peer.slot == 0 ? "red" : "blue") + " slot for " +
         std::to_string(static_cast<int>(options_.reconnectGrace)) + " s for a reconnect");
  } else {
    s = Slot{};
    s.held = readyTargets(core_.world(), peer.slot);
    seatWaitingPlayers();
  }
  broadcastLobby();
}

void MatchServer::onMessage(net::PeerId p, const net::Message& message, double now) {
  auto it = peers_.find(p);
  if (it == peers_.end()) return;
  Peer& peer = it->second;
  if (peer.state != Peer::State::Player) {
    ++stats_.unexpected;  // spectators only listen
    return;
  }
  Slot& slot = slots_[peer.slot];
  if (auto* ready = std::get_if<net::Ready>(&message)) {
    if (phase_ != net::Phase::Lobby) return;
    if (slot.ready == ready->ready) {
      ++stats_.readyRepeats;  // nothing changed: nothing to log or broadcast
      return;
    }
    slot.readyTokens = std::min(kReadyBurst, slot.readyTokens + (now - slot.readyRefilledAt) / kReadySeconds);
    slot.readyRefilledAt = now;
    if (slot.readyTokens < 1) {
      ++stats_.readyTogglesIgnored;
      ++slot.readyIgnored;
      return;
    }
    slot.readyTokens -= 1;
    slot.ready = ready->ready;
    if (slot.readyIgnored)
      log_(who(p) + " toggled Ready too often: " + std::to_string(slot.readyIgnored) + " change(s) ignored");
    slot.readyIgnored = 0;
    log_(who(p) + (slot.ready ? " is ready" : " is not ready"));
    broadcastLobby();
    // A server that plays a set number of matches starts no more while the last result goes out.
    const bool allPlayed = options_.matches > 0 && static_cast<int>(results_.size()) >= options_.matches;
    if (slots_[0].ready && slots_[1].ready && slots_[0].peer && slots_[1].peer && !allPlayed) startMatch(now);
  } else if (auto* input = std::get_if<net::Input>(&message)) {
    if (phase_ == net::Phase::Running) onInput(slot, *input);
  } else {
    ++stats_.unexpected;
  }
}

void MatchServer::onJoined(net::PeerId p, const net::Hello& hello) {
  Peer peer;
  peer.address = connections_->address(p);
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
      connections_->drop(stale);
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
    return connections_->refuse(p, net::Reason::MatchFull,
                                hello.role == net::Role::Player
                                    ? "both player slots are taken and the spectator seats are full"
                                    : "the spectator seats are full");
  net::Welcome w = welcomeFor(slot);
  peer.wantsSeat = hello.role == net::Role::Player;
  peer.arrival = ++arrivals_;
  peers_[p] = peer;
  Peer& joined = peers_[p];
  if (slot >= 0) {
    Slot& s = slots_[slot];
    const bool reconnect = s.occupied;
    if (!reconnect) {
      s.token = net::randomToken();
      s.name = joined.name;
      s.ready = false;
    }
    s.occupied = true;
    s.peer = p;
    joined.state = Peer::State::Player;
    joined.slot = slot;
    w.token = s.token;
    log_(who(p) + (reconnect ? " reconnected" : " joined"));
  } else {
    joined.state = Peer::State::Spectator;
    log_(who(p) + " joined as a spectator" + (hello.role == net::Role::Player ? " (the player slots are taken)" : ""));
  }
  send(p, net::kControlChannel, w);
  // A player of the last match who lost the link near its end still learns the result.
  if (lastOver_ && phase_ != net::Phase::Running && hello.reconnectToken &&
      (hello.reconnectToken == lastMatchTokens_[0] || hello.reconnectToken == lastMatchTokens_[1]))
    send(p, net::kControlChannel, *lastOver_);
  broadcastLobby();
}

net::Welcome MatchServer::welcomeFor(int slot) const {
  net::Welcome w;
  w.slot = slot;
  w.gameSpeed = options_.gameSpeed;
  w.tickHz = static_cast<uint16_t>(core_.tickHz());
  w.inputDelayTicks = static_cast<uint16_t>(options_.inputDelayTicks);
  w.serverName = options_.name.substr(0, net::kMaxNameLength);
  w.serverRun = serverRun_;
  return w;
}

void MatchServer::seatWaitingPlayers() {
  if (phase_ != net::Phase::Lobby) return;
  for (int c = 0; c < 2; ++c) {
    if (slots_[c].occupied) continue;
    net::PeerId next = 0;
    uint64_t earliest = UINT64_MAX;
    for (const auto& [p, peer] : peers_)
      if (peer.state == Peer::State::Spectator && peer.wantsSeat && peer.arrival < earliest) next = p, earliest = peer.arrival;
    if (!next) return;
    Peer& peer = peers_[next];
    Slot& s = slots_[c];
    s = Slot{};
    s.held = readyTargets(core_.world(), c);
    s.occupied = true;
    s.peer = next;
    s.token = net::randomToken();
    s.name = peer.name;
    peer.state = Peer::State::Player;
    peer.slot = c;
    net::Welcome w = welcomeFor(c);
    w.token = s.token;
    send(next, net::kControlChannel, w);
    log_(who(next) + " takes the free seat");
  }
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
    slot.plan = input.plan, slot.command = input.command;
}

void MatchServer::send(net::PeerId p, net::Channel ch, const net::Message& m) { connections_->send(p, ch, m); }

void MatchServer::forfeitAbsentPlayers(double now) {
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
    slots_[c].command = {};
    slots_[c].newestInput = 0;
    slots_[c].held = readyTargets(core_.world(), c);
  }
  if (!options_.replayDir.empty()) replay_.begin(core_, contentHash_);
  phase_ = net::Phase::Running;
  startAt_ = now + options_.countdown;
  nextTickAt_ = now;
  log_("match " + std::to_string(results_.size() + 1) + " starts: red " + net::quotedForLog(slots_[0].name) +
       " vs blue " + net::quotedForLog(slots_[1].name));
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
    // Clamped to what the wire carries: a player silent for 9 hours is still only "late".
    s.slack = static_cast<int32_t>(std::clamp<int64_t>(static_cast<int64_t>(s.newestInput) - t, -net::kMaxInputSlack, net::kMaxInputSlack));
    s.inputs.erase(s.inputs.begin(), s.inputs.upper_bound(t));
    if (options_.recordTicks) record.targets[c] = s.held;
  }
  core_.tick(slots_[0].held, slots_[1].held);
  if (!core_.fault().empty()) return endMatch(lastNow_, false, -1, core_.fault());
  replay_.add(core_, slots_[0].held, slots_[1].held);
  record.checksum = core_.checksum();
  ++stats_.ticks;
  if (options_.recordTicks) applied_.push_back(std::move(record));
  broadcastSnapshot();
  stats_.addTickCpu(cpuSeconds() - cpu0);
  if (core_.referee().over()) endMatch(lastNow_, false, -1);
}

void MatchServer::endMatch(double now, bool forfeit, int forfeitWinner, const std::string& abandoned) {
  MatchResult r;
  const Referee& m = core_.referee();
  r.forfeit = forfeit;
  r.abandoned = abandoned;
  r.outcome = forfeit ? MatchOutcome::Points : !abandoned.empty() ? MatchOutcome::Draw : m.outcome();
  r.winner = forfeit ? forfeitWinner : !abandoned.empty() ? -1 : m.winner();
  for (int c = 0; c < 2; ++c) {
    r.health[c] = m.health(c);
    r.landed[c] = m.punchesLanded(c);
  }
  r.ticks = core_.tickCount();
  r.finalChecksum = core_.checksum();
  results_.push_back(r);
  std::ostringstream text;
  text << "match " << results_.size() << " over after " << r.ticks << " ticks: ";
  if (!abandoned.empty()) text << "abandoned, no result (" << abandoned << ")";
  else if (r.winner < 0) text << "draw";
  else text << (r.winner == 0 ? "red " : "blue ") << net::quotedForLog(slots_[r.winner].name) << " wins";
  if (abandoned.empty())
    text << (forfeit ? " by forfeit" : std::string(" by ") + outcomeName(r.outcome));
  text << "; health " << r.health[0] << " : " << r.health[1] << ", punches " << r.landed[0] << " : " << r.landed[1];
  log_(text.str());
  if (replay_.recording()) writeReplay(forfeit);
  net::MatchOver over;
  over.status = core_.status();
  if (!abandoned.empty()) {
    over.status.winner = -1;
    over.status.outcome = static_cast<uint8_t>(MatchOutcome::Draw);
  }
  if (forfeit) {
    over.status.winner = forfeitWinner;
    over.status.outcome = static_cast<uint8_t>(MatchOutcome::Points);
  }
  over.forfeit = forfeit;
  over.text = text.str().substr(0, net::kMaxTextLength);
  for (auto& [p, peer] : peers_) send(p, net::kControlChannel, over);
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
    const auto removed = sparring::pruneReplays(options_.replayDir, static_cast<size_t>(std::max(1, options_.replayKeep)),
                                      options_.replayMaxBytes, path);
    if (!removed.empty())
      log_("removed " + std::to_string(removed.size()) + " old replay(s), keeping at most " +
           std::to_string(options_.replayKeep) + " files and " + std::to_string(options_.replayMaxBytes >> 20) + " MiB");
  } catch (const std::exception& e) {  // a full disk must not stop the server
    log_("match " + std::to_string(results_.size()) + " has no replay: " + e.what());
  }
}

net::ServerStatus MatchServer::status() const {
  net::ServerStatus st;
  st.name = options_.name;
  st.gameVersion = gameVersion();
  st.phase = phase_;
  // A private server tells strangers whether a seat is free, not who sits in it.
  for (int c = 0; c < 2; ++c)
    if (slots_[c].occupied)
      st.players[c] = privateMatch_ ? "(private)" : slots_[c].name.empty() ? "?" : slots_[c].name;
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
  for (auto& [p, peer] : peers_) send(p, net::kControlChannel, l);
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
    s.commands[c] = slots_[c].command;
  }
  s.state = core_.state();
  s.checksum = core_.checksum();
  const std::vector<uint8_t> bytes = net::encode(s, core_.shape());
  for (auto& [p, peer] : peers_) {
    connections_->sendBytes(p, net::kSnapshotChannel, bytes);
    ++stats_.snapshotsSent;
    stats_.snapshotBytes += static_cast<long>(bytes.size());
  }
}

}  // namespace sparring
