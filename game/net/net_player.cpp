#include "game/net/net_player.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "game/offline_match.h"
#include "net/state_codec.h"

namespace sparring {

const char* opponentPredictionName(OpponentPrediction p) {
  switch (p) {
    case OpponentPrediction::Hold: return "hold";
    case OpponentPrediction::Plan: return "plan";
    case OpponentPrediction::Plans: return "plans";
  }
  return "?";
}

const std::map<std::string, OpponentPrediction>& opponentPredictionsByName() {
  static const std::map<std::string, OpponentPrediction> byName = [] {
    std::map<std::string, OpponentPrediction> m;
    for (auto p : {OpponentPrediction::Hold, OpponentPrediction::Plan, OpponentPrediction::Plans})
      m[opponentPredictionName(p)] = p;
    return m;
  }();
  return byName;
}

const char* statusName(NetPlayer::Status s) {
  switch (s) {
    case NetPlayer::Status::Idle: return "idle";
    case NetPlayer::Status::Connecting: return "connecting";
    case NetPlayer::Status::Handshake: return "handshake";
    case NetPlayer::Status::Lobby: return "lobby";
    case NetPlayer::Status::Playing: return "playing";
    case NetPlayer::Status::Spectating: return "spectating";
    case NetPlayer::Status::Refused: return "refused";
    case NetPlayer::Status::Reconnecting: return "reconnecting";
    case NetPlayer::Status::Disconnected: return "disconnected";
  }
  return "?";
}

NetPlayer::NetPlayer(const Content& content, NetPlayerOptions options, LogSink log)
    : content_(content), settings_(underRules(content.controller, content.rules)), options_(std::move(options)),
      log_(std::move(log)), predictor_(content.scene, content.rules, Quantization::Off),
      shape_(predictor_.shape()), handshake_(options_.password, options_.joinOpen) {
  options_.redundancy = std::clamp(options_.redundancy, 1, net::kMaxInputsPerPacket);
}

NetPlayer::~NetPlayer() { disconnect(); }

void NetPlayer::connect(const std::string& address, double now) { connect(net::connectUdp(address), now); }

void NetPlayer::connect(std::unique_ptr<net::ClientTransport> link, double now) {
  link_ = std::move(link);
  connectUntil_ = now + options_.connectSeconds;
  connectStartedAt_ = now;
  lastUpdate_ = now;
  attempts_ = 0;
  failure_.clear();
  openConnection();
  log_("connecting to " + link_->serverAddress());
}

void NetPlayer::openConnection() {
  connected_ = false;
  ++attempts_;
  attemptStartedAt_ = lastUpdate_;
  link_->setSeatTag(options_.role == net::Role::Player ? net::seatTag(options_.reconnectToken) : 0);
  link_->open(lastUpdate_);
  if (status_ != Status::Reconnecting) status_ = Status::Connecting;
}

void NetPlayer::closeLink() {
  if (link_) link_->close();
  connected_ = false;
}

bool NetPlayer::linkOpen() const { return link_ && link_->isOpen(); }

void NetPlayer::disconnect() {
  reconnectAt_ = -1;
  if (!linkOpen()) {
    if (status_ == Status::Reconnecting) status_ = Status::Disconnected;
    return;
  }
  if (status_ != Status::Disconnected && status_ != Status::Refused)
    link_->disconnect(link_->server(), static_cast<uint32_t>(net::Reason::ClientQuit), net::Transport::Close::AfterQueued);
  closeLink();
  if (status_ != Status::Refused) status_ = Status::Disconnected;
}

std::string NetPlayer::noAnswerText(double now) const {
  char text[200];
  std::snprintf(text, sizeof text, "no server answers at %s (%d attempt%s over %.0f s)", link_->serverAddress().c_str(),
                attempts_, attempts_ == 1 ? "" : "s", now - connectStartedAt_);
  return text;
}

void NetPlayer::startOver(const std::string& why, double secondsLeft) {
  closeLink();
  ++stats_.reconnects;
  char left[48];
  std::snprintf(left, sizeof left, "; trying again (%.0f s left)", secondsLeft);
  log_(why + left);
  openConnection();
}

void NetPlayer::giveUp(const std::string& why) {
  closeLink();
  reconnectAt_ = -1;
  status_ = Status::Disconnected;
  failure_ = why;
  log_(why);
}

void NetPlayer::connectionLost(uint32_t reasonData, double now) {
  const bool wasConnected = connected_;
  closeLink();
  if (status_ == Status::Refused) return;
  const auto reason = static_cast<net::Reason>(std::min<uint32_t>(reasonData, static_cast<uint32_t>(net::Reason::Count)));
  const bool serverSaidWhy = reasonData != 0;
  // Not in yet (no answer, or the handshake took too long on a bad link): try again for a while.
  const bool retryable = !serverSaidWhy || reason == net::Reason::HandshakeTimeout;
  if (retryable && !welcome_) {
    if (now < connectUntil_) {
      reconnectAt_ = now + 0.5;
      return;
    }
    return giveUp(wasConnected ? "the server at " + link_->serverAddress() + " did not finish the handshake"
                             : noAnswerText(now));
  }
  // A player who loses the link (not one the server sent away) tries to take the slot
  // back; an attempt whose handshake was too slow on a bad link is one more try.
  const bool retryReconnect = !serverSaidWhy || (reason == net::Reason::HandshakeTimeout && status_ == Status::Reconnecting);
  if (retryReconnect && token() != 0 && options_.reconnectSeconds > 0) {
    if (status_ != Status::Reconnecting) {
      reconnectUntil_ = now + options_.reconnectSeconds;
      log_("connection lost; reconnecting for up to " + std::to_string(static_cast<int>(options_.reconnectSeconds)) + " s");
    }
    status_ = Status::Reconnecting;
    options_.reconnectToken = token();
    planning_ = false;
    if (now < reconnectUntil_) {
      reconnectAt_ = now + 0.25;
      return;
    }
  }
  giveUp(std::string("disconnected: ") + (serverSaidWhy ? net::reasonText(reason) : "connection lost or timed out"));
}

void NetPlayer::setReady(bool ready) {
  ready_ = ready;
  if (status_ == Status::Lobby) send(net::kControlChannel, net::Ready{ready});
}

void NetPlayer::send(net::Channel ch, const net::Message& m) {
  if (linkOpen() && connected_) link_->sendMessage(link_->server(), ch, m, shape_);
}

void NetPlayer::update(double now) {
  lastUpdate_ = now;
  if (link_ && !link_->isOpen() && reconnectAt_ >= 0 && now >= reconnectAt_) {
    reconnectAt_ = -1;
    ++stats_.reconnects;
    openConnection();
  }
  // On a lossy link one connect attempt can hang in ENet's backoff for many seconds; a
  // fresh attempt starts over at the short retransmission timeout.
  const double deadline = status_ == Status::Reconnecting ? reconnectUntil_ : connectUntil_;
  const bool connecting = status_ == Status::Connecting || status_ == Status::Reconnecting;
  if (linkOpen() && !connected_ && now - attemptStartedAt_ > 3.0 && now < deadline && connecting)
    startOver("no answer from " + link_->serverAddress() + " yet", deadline - now);
  // A connection can also stall after it is made: ENet may report it while the server
  // never completed it (its last acknowledgement lost on a bad link), and such a server
  // neither answers the Hello nor times us out. An attempt not welcomed by then starts over.
  const bool handshaking = status_ == Status::Handshake || status_ == Status::Reconnecting;
  if (linkOpen() && connected_ && handshaking && now - attemptStartedAt_ > kAttemptSeconds && now < deadline)
    startOver("no welcome from " + link_->serverAddress() + " within " + std::to_string(static_cast<int>(kAttemptSeconds)) + " s",
              deadline - now);
  // Not in by the deadline: say so now rather than wait out ENet's own timeout.
  if (!welcome_ && now >= connectUntil_ && (status_ == Status::Connecting || status_ == Status::Handshake)) {
    return giveUp(status_ == Status::Handshake ? "the server at " + link_->serverAddress() +
                                                     " did not finish the handshake"
                                               : noAnswerText(now));
  }
  if (status_ == Status::Reconnecting && !connected_ && now >= reconnectUntil_)
    return giveUp("connection lost; could not get back into " + link_->serverAddress() + " within " +
                  std::to_string(static_cast<int>(options_.reconnectSeconds)) + " s");
  if (!linkOpen()) return;
  net::TransportEvent e;
  for (int i = 0; i < 1024 && linkOpen() && link_->poll(now, e); ++i) {
    switch (e.type) {
      case net::TransportEvent::Type::Connect: {
        connected_ = true;
        lastHeard_ = now;
        if (status_ != Status::Reconnecting) status_ = Status::Handshake;
        net::Hello h;
        h.protocol = options_.protocol;
        h.gameVersion = options_.gameVersion;
        h.contentHash = content_.hash;
        h.role = options_.role;
        h.reconnectToken = options_.reconnectToken;
        h.name = options_.name;
        send(net::kControlChannel, handshake_.start(h));
        break;
      }
      case net::TransportEvent::Type::Disconnect:
        connectionLost(e.data, now);
        return;
      case net::TransportEvent::Type::Receive: {
        lastHeard_ = now;
        std::string error;
        auto m = net::decode(e.bytes, shape_, &error);
        if (!m) {
          ++stats_.malformed;
          continue;
        }
        onMessage(*m, now);
        break;
      }
      case net::TransportEvent::Type::None: break;
    }
  }
  // A server that dropped us sends nothing more, and during a match we send nothing
  // reliable that ENet could time out on: while snapshots should flow, silence this
  // long is a lost connection.
  const bool snapshotsFlow = status_ == Status::Playing ||
                             (status_ == Status::Spectating && snapshot_ && snapshot_->phase == net::Phase::Running);
  if (linkOpen() && connected_ && snapshotsFlow && now - lastHeard_ > options_.silenceSeconds) {
    log_("nothing from the server for " + std::to_string(static_cast<int>(options_.silenceSeconds)) + " s");
    link_->close();
    connectionLost(0, now);
    return;
  }
  // Until planning starts, ping often: ENet's round-trip estimate learns only from
  // acknowledged reliable packets, and the first guess of the lead depends on it.
  if (linkOpen() && connected_ && !planning_ && now - lastPing_ > 0.05) {
    link_->ping();
    lastPing_ = now;
  }
  if (status_ == Status::Playing) planNextTick(now);
  if (linkOpen()) link_->flush();
}

void NetPlayer::refuseServer(net::Reason reason, const std::string& text) {
  status_ = Status::Refused;
  refusal_ = reason;
  refusalText_ = text;
  log_("refused: " + refusalText_);
  disconnect();
}

void NetPlayer::onMessage(const net::Message& m, double now) {
  if (auto* w = std::get_if<net::Welcome>(&m)) {
    if (!handshake_.mayJoin()) {
      refuseServer(net::Reason::BadHandshake, "the server welcomed this client before the handshake was done "
                                              "(a private server must prove the password first)");
      return;
    }
    if (w->tickHz != predictor_.tickHz()) {  // the content hash covers the rules, so only a broken server gets here
      refuseServer(net::Reason::ContentMismatch, "the server ticks at " + std::to_string(w->tickHz) +
                                                     " Hz, this client's rules at " + std::to_string(predictor_.tickHz()) + " Hz");
      return;
    }
    // Another server run (a restarted server): what this client knew of the last match
    // (its snapshot, its result, its plans) is not of this server, and would hide its
    // lobby and ticks. The same run keeps it, so that a result sent again after a
    // reconnect is not heard as a second one.
    if (!welcome_ || welcome_->serverRun != w->serverRun) {
      snapshot_.reset();
      over_.reset();
      clockValid_ = false;
      forgetPlanning();
    }
    welcome_ = *w;
    status_ = w->slot >= 0 ? Status::Lobby : Status::Spectating;
    log_(w->slot >= 0 ? std::string("joined '") + w->serverName + "' as " + (w->slot == 0 ? "red" : "blue")
                      : std::string("joined '") + w->serverName + "' as a spectator");
    if (w->slot >= 0 && (!controller_ || controller_->self() != w->slot)) {
      if (options_.deadlineFraction > 0) {
        settings_.evaluationsPerTick = 0;
        settings_.deadlineSeconds = options_.deadlineFraction / ticksPerSecond();
      }
      controller_ = std::make_unique<BoxerController>(content_.scene, w->slot, settings_, options_.threads);
      const int opp = 1 - w->slot;
      oppLo_.clear();
      oppHi_.clear();
      for (const auto& j : content_.scene.characters[opp].def.joints)
        for (const auto& d : j.dofs) oppLo_.push_back(d.lo), oppHi_.push_back(d.hi);
    }
  } else if (auto* c = std::get_if<net::Challenge>(&m)) {
    if (status_ != Status::Handshake && status_ != Status::Reconnecting) return;
    auto reply = handshake_.answer(*c);
    if (auto* refusal = std::get_if<net::ClientHandshake::Refusal>(&reply)) {
      refuseServer(refusal->reason, refusal->text);
      return;
    }
    send(net::kControlChannel, std::get<net::Answer>(reply));
  } else if (auto* k = std::get_if<net::Confirm>(&m)) {
    if (status_ != Status::Handshake && status_ != Status::Reconnecting) return;
    if (auto refusal = handshake_.confirm(*k)) refuseServer(refusal->reason, refusal->text);
  } else if (auto* r = std::get_if<net::Refuse>(&m)) {
    status_ = Status::Refused;
    refusal_ = r->reason;
    refusalText_ = r->text;
    log_("refused: " + r->text);
  } else if (auto* l = std::get_if<net::LobbyStatus>(&m)) {
    lobby_ = *l;
    if (slot() < 0) return;
    if (l->phase == net::Phase::Running) {
      if (status_ == Status::Lobby) over_.reset();
      status_ = Status::Playing;
    } else if (!(snapshot_ && snapshot_->phase == net::Phase::Running && !over_)) {
      // (A lobby message that left before the start, overtaken by the snapshots of the
      // running match, changes nothing: the snapshots' phase is newer.)
      status_ = Status::Lobby;
      planning_ = false;
      if (l->phase == net::Phase::Lobby && !l->ready[slot()] && (options_.autoReady || ready_))
        send(net::kControlChannel, net::Ready{true});
    }
  } else if (auto* s = std::get_if<net::Snapshot>(&m)) {
    onSnapshot(*s, now);
  } else if (auto* o = std::get_if<net::MatchOver>(&m)) {
    if (!over_ || over_->text.empty()) log_(o->text);
    over_ = *o;
    overMatch_ = snapshot_ ? snapshot_->match : 0;
    planning_ = false;
  }
}

void NetPlayer::forgetPlanning() {
  planning_ = false;
  sent_.clear();
  sentAt_.clear();
  predictedAt_.clear();
  opponentPlans_.clear();
}

void NetPlayer::onSnapshot(const net::Snapshot& s, double now) {
  if (snapshot_) {
    const bool newMatch = s.match != snapshot_->match;
    // The countdown repeats the first snapshot: it only brings the server's view of our inputs.
    if (s.match == snapshot_->match && s.tick == snapshot_->tick && s.tick == 0) {
      snapshot_->inputSlack[0] = s.inputSlack[0], snapshot_->inputSlack[1] = s.inputSlack[1];
      snapshot_->newestInput[0] = s.newestInput[0], snapshot_->newestInput[1] = s.newestInput[1];
      snapshot_->plans[0] = s.plans[0], snapshot_->plans[1] = s.plans[1];
      rememberOpponentPlan(s);
      return;
    }
    const bool older = s.match == snapshot_->match && s.tick <= snapshot_->tick;
    // Matches only count up; a snapshot of an earlier match is a late straggler.
    if (older || (newMatch && static_cast<uint16_t>(s.match - snapshot_->match) > 0x8000)) {
      ++stats_.stale;
      return;
    }
    if (newMatch) forgetPlanning();
  }
  ++stats_.snapshots;
  // The server sends one snapshot per tick: a gap in the ticks is snapshots the link lost.
  if (snapshot_ && s.match == snapshot_->match && s.tick > snapshot_->tick + 1) stats_.snapshotsMissed += s.tick - snapshot_->tick - 1;
  if (snapshot_ && s.match != snapshot_->match) clockValid_ = false;
  // The server's clock: the least delayed snapshot tells it best; drift slowly toward
  // later ones so a server that slipped is followed. Countdown snapshots (tick 0) do not tick.
  if (s.tick > 0 && welcome_) {
    const double estimate = s.tick - now * ticksPerSecond();
    if (!clockValid_ || estimate > clockOffset_ || estimate < clockOffset_ - 30) clockOffset_ = estimate;
    else clockOffset_ -= 0.01;
    clockValid_ = true;
  }
  // Resync: the state is the server's bit for bit, which the checksum confirms.
  predictor_.restore(s.state, s.tick);
  if (predictor_.checksum() != s.checksum) {
    if (stats_.divergences++ == 0) log_("state diverged from the server at tick " + std::to_string(s.tick));
  }
  if (auto it = predictedAt_.find(s.tick); it != predictedAt_.end()) recordPredictionError(it->second, s.state);
  predictedAt_.erase(predictedAt_.begin(), predictedAt_.upper_bound(s.tick));
  rememberOpponentPlan(s);
  for (auto it = sentAt_.begin(); it != sentAt_.end() && it->first < s.tick;) {
    NetPlayerStats::keep(stats_.inputLatency, now - it->second);
    it = sentAt_.erase(it);
  }
  // Aim inputs to arrive inputDelayTicks early: move the lead by the worst slack the
  // server saw over a few snapshots (quickly up when late, slowly down when early).
  // Only snapshots of ticks planned with the current lead count: the effect of a
  // change takes a round trip to show, and reacting sooner overshoots.
  if (slot() >= 0 && s.phase == net::Phase::Running && planning_ && s.tick > leadSettledAfter_) {
    minSlack_ = std::min(minSlack_, s.inputSlack[slot()]);
    if (++snapshotsSinceAdjust_ >= kAdjustEvery) {
      const int target = welcome_->inputDelayTicks;
      const int before = lead_;
      if (minSlack_ < target) lead_ = std::min(maxLead(), lead_ + std::min(10, target - minSlack_));
      else if (minSlack_ > target + 2 && lead_ > 1) --lead_;
      if (lead_ != before) leadSettledAfter_ = nextTick_;
      snapshotsSinceAdjust_ = 0;
      minSlack_ = INT32_MAX;
    }
  }
  snapshot_ = s;
  // The phase also rides on every snapshot, so a lost reliable message (the start, the
  // end) costs a tick, not a retransmission timeout.
  if (slot() >= 0 && over_ && s.match != overMatch_ && s.phase == net::Phase::Running) over_.reset();  // a new match
  if (slot() >= 0 && !(over_ && s.match == overMatch_)) {
    if (s.phase == net::Phase::Running && status_ == Status::Lobby) status_ = Status::Playing;
    if (s.phase == net::Phase::Over && !over_) {
      over_ = net::MatchOver{s.status, false, ""};  // the full text follows reliably
      overMatch_ = s.match;
      planning_ = false;
      if (status_ == Status::Playing) status_ = Status::Lobby;
    }
  }
}

void NetPlayer::rememberOpponentPlan(const net::Snapshot& s) {
  if (slot() < 0) return;
  const net::PlanWire& wire = s.plans[1 - slot()];
  if (wire.present) opponentPlans_[wire.tick] = planFromWire(wire);
  // Only the plan in force at the snapshot's tick and later ones can still apply.
  auto inForce = opponentPlans_.upper_bound(s.tick);
  if (inForce != opponentPlans_.begin()) opponentPlans_.erase(opponentPlans_.begin(), std::prev(inForce));
  while (opponentPlans_.size() > 64) opponentPlans_.erase(opponentPlans_.begin());  // a hostile server's stream of future plans
}

const std::pair<const uint32_t, TargetPlan>* NetPlayer::opponentPlanAt(uint32_t tick) const {
  if (options_.opponentPrediction == OpponentPrediction::Hold || opponentPlans_.empty()) return nullptr;
  if (options_.opponentPrediction == OpponentPrediction::Plan) {
    const auto& newest = *opponentPlans_.rbegin();
    return newest.first <= tick ? &newest : nullptr;
  }
  auto it = opponentPlans_.upper_bound(tick);
  return it == opponentPlans_.begin() ? nullptr : &*std::prev(it);
}

void NetPlayerStats::keep(std::vector<double>& samples, double x) {
  if (samples.size() >= kMaxSamples) samples.erase(samples.begin(), samples.begin() + kMaxSamples / 4);
  samples.push_back(x);
}

void NetPlayer::recordPredictionError(const WorldState& predicted, const WorldState& truth) {
  NetPlayerStats::keep(stats_.predictionError, net::stateError(predicted, truth).position);
  // Bodies are red's bones, then blue's.
  const size_t redBodies = content_.scene.characters[0].def.bones.size();
  const size_t blueBodies = content_.scene.characters[1].def.bones.size();
  const double red = net::worstPositionError(predicted, truth, 0, redBodies);
  const double blue = net::worstPositionError(predicted, truth, redBodies, blueBodies);
  NetPlayerStats::keep(stats_.ownError, slot() == 1 ? blue : red);
  NetPlayerStats::keep(stats_.opponentError, slot() == 1 ? red : blue);
}

void NetPlayer::predictTo(uint32_t tick) {
  const net::Snapshot& s = *snapshot_;
  predictor_.restore(s.state, s.tick);
  const int self = slot(), opp = 1 - self;
  std::vector<double> oppTargets(oppLo_.size());
  // Bounded whatever the ticks say: a server's clock and ticks can be made up.
  const uint64_t until = std::min<uint64_t>(tick, uint64_t{s.tick} + kMaxLead + kMaxPredictBeyondLead);
  for (uint32_t t = s.tick; t < until; ++t) {
    std::span<const double> targets[2];  // empty: that boxer holds its targets
    if (auto it = sent_.find(t); it != sent_.end()) targets[self] = it->second;
    const uint32_t newest = opponentPlans_.empty() ? 0 : opponentPlans_.rbegin()->first;
    if (const auto* plan = opponentPlanAt(t)) {
      // The plan made for tick P gives the targets of tick P + k at k + 1 (as the boxer executes it).
      const int reach = options_.opponentPlanTicks > 0 ? std::min(options_.opponentPlanTicks, plan->second.horizonTicks())
                                                       : plan->second.horizonTicks();
      const double ahead = std::min<double>(t - plan->first + 1, reach);
      evaluatePlan(plan->second, ahead, oppLo_, oppHi_, oppTargets);
      targets[opp] = oppTargets;
    }
    if (options_.recordPredictions && !opponentPlans_.empty() && t == newest + 1 && !targets[opp].empty())
      stats_.opponentGuesses.emplace(t, std::vector<double>(targets[opp].begin(), targets[opp].end()));
    predictor_.tick(targets[0], targets[1]);
  }
}

// How far past the opponent's newest plan this player predicts, over the recent ticks (the
// 90th percentile, so jitter and losses are covered): a peer on a like link predicts this
// player's plans as far, so the commitment covers that and kFollowLinkMargin more (a
// deviation cost lets the last committed ticks drift, and a knot past them moves them).
// Never less than the settings' ticks: the peer's link may be slower than this one's
// (a bot beside the server, a person across the internet).
void NetPlayer::followLinkWithCommitment(uint32_t tick) {
  if (opponentPlans_.empty() || opponentPlans_.rbegin()->first > tick) return;
  recentLags_.push_back(static_cast<int>(std::min<uint32_t>(tick - opponentPlans_.rbegin()->first, 60)));
  while (recentLags_.size() > 60) recentLags_.pop_front();
  std::vector<int> sorted(recentLags_.begin(), recentLags_.end());
  const auto p90 = sorted.begin() + static_cast<long>(sorted.size() * 9 / 10);
  std::nth_element(sorted.begin(), p90, sorted.end());
  stats_.commitTicks = std::max(settings_.commitment.ticks, *p90 + kFollowLinkMargin);
  controller_->setCommitmentTicks(stats_.commitTicks);
}

int NetPlayer::maxLead() const {
  const double msPerTick = 1000.0 / ticksPerSecond();
  const int rttTicks = static_cast<int>(std::ceil(roundTripMs() / msPerTick));
  return std::min(kMaxLead, (welcome_ ? welcome_->inputDelayTicks : 2) + 2 * rttTicks + 8);
}

void NetPlayer::planNextTick(double now) {
  if (!snapshot_ || snapshot_->phase != net::Phase::Running || !controller_) return;
  const uint32_t k = snapshot_->tick;
  if (!planning_) {
    // First guess of the lead: a round trip in ticks plus the input delay.
    planning_ = true;
    const double msPerTick = 1000.0 / ticksPerSecond();
    lead_ = std::min(maxLead(), welcome_->inputDelayTicks + static_cast<int>(std::ceil(roundTripMs() / msPerTick)));
    snapshotsSinceAdjust_ = 0;
    minSlack_ = INT32_MAX;
    // In the countdown (tick 0) start from the first tick; joining late, ahead of the server.
    nextTick_ = k == 0 ? 0 : k + lead_;
    // Never plan a tick twice: the server keeps the first action it got for a tick.
    if (!sent_.empty() && sentMatch_ == snapshot_->match) nextTick_ = std::max(nextTick_, sent_.rbegin()->first + 1);
    leadSettledAfter_ = nextTick_;
    controller_->forgetPlan();
    if (options_.recordActions && (sentLog_.empty() || loggedMatch_ != snapshot_->match)) {
      sentLog_.emplace_back();  // one log per match, also across a reconnect
      loggedMatch_ = snapshot_->match;
    }
  }
  if (nextTick_ < k) {  // fell behind the server: those ticks were held; plan afresh ahead
    stats_.skippedTicks += k + lead_ - nextTick_;
    nextTick_ = k + lead_;
    controller_->forgetPlan();
    // Planning, not the link, was too slow: what the server saw meanwhile says nothing about the lead.
    leadSettledAfter_ = nextTick_;
    snapshotsSinceAdjust_ = 0;
    minSlack_ = INT32_MAX;
  }
  // Paced by the estimated server clock, not by when snapshots happen to arrive.
  const double serverTick = clockValid_ ? now * ticksPerSecond() + clockOffset_ : k;
  if (nextTick_ > std::max<double>(k, std::floor(serverTick)) + lead_) return;
  const uint32_t t = nextTick_;
  const auto t0 = std::chrono::steady_clock::now();
  const auto p0 = std::chrono::steady_clock::now();
  predictTo(t);
  NetPlayerStats::keep(stats_.predictSeconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - p0).count());
  const WorldState predicted = predictor_.state();
  predictedAt_[t] = predicted;
  if (options_.recordPredictions) stats_.predictions[t] = predicted;
  const int self = slot();
  if (source_) controller_->setCommand(source_(predictor_.world(), self, controller_->tickSeconds()));
  if (settings_.commitment.followLink) followLinkWithCommitment(t);
  OpponentModel model;
  if (const auto* plan = opponentPlanAt(t)) {
    model.plan = plan->second;
    model.ageTicks = static_cast<int>(t - plan->first);
  }
  auto action = controller_->tick(predicted, model);
  // What the server will apply: the action as the wire carries it.
  std::vector<double> quantized(action.begin(), action.end());
  for (double& a : quantized) a = std::round(a / net::kAngleStep) * net::kAngleStep;
  sent_[t] = quantized;
  sentMatch_ = snapshot_->match;
  if (options_.recordActions && !sentLog_.empty()) sentLog_.back()[t] = quantized;
  sentAt_[t] = now;
  NetPlayerStats::keep(stats_.planSeconds, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

  net::Input in;
  in.firstTick = t;
  for (int i = 1; i < options_.redundancy && sent_.count(in.firstTick - 1) && in.firstTick > 0; ++i) --in.firstTick;
  for (uint32_t u = in.firstTick; u <= t; ++u) in.actions.push_back(sent_[u]);
  in.plan = planToWire(controller_->plan(), t);
  in.command = commandToWire(controller_->command());
  send(net::kInputChannel, in);
  ++stats_.inputsSent;
  plannedTick_ = t;
  sent_.erase(sent_.begin(), sent_.lower_bound(k > 2 ? k - 2 : 0));
  ++nextTick_;
}

}  // namespace sparring
