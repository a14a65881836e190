#include "game/client/net_session.h"

#include <algorithm>

#include "net/state_codec.h"

namespace sparring::client {

NetSession::NetSession(const Content& content, const NetSessionOptions& params) {
  tickSeconds_ = 1.0 / content.rules.tickHz;
  std::string address;
  if (params.host) {
    ServerOptions o;
    o.port = params.port;
    o.name = params.player.name + "'s ring";
    o.gameSpeed = params.speed;
    o.password = params.player.password;
    server_ = std::make_unique<MatchServer>(content, o, [this](const std::string& l) { addLog("server: " + l); });
    port_ = server_->port();
    address = "127.0.0.1:" + std::to_string(port_);
  } else {
    const net::HostPort server = net::parseHostPort(params.address);
    address = server.text();
    port_ = server.port;
  }
  NetPlayerOptions po = params.player;
  if (params.smoothingSeconds > 0) smoother_.emplace(params.smoothingSeconds);
  hitWorld_ = std::make_unique<World>(content.scene);
  if (params.spectate && !params.host) po.role = net::Role::Spectator;
  player_ = std::make_unique<NetPlayer>(content, po, [this](const std::string& l) { addLog(l); });
  player_->setCommandSource([this](const World&, int, double) { return humanCommand(); });
  player_->connect(address, 0);
  thread_ = std::thread([this] { loop(); });
}

NetSession::~NetSession() {
  quit_ = true;
  if (thread_.joinable()) thread_.join();
  player_->disconnect();
  if (server_) server_->shutdown();
}

void NetSession::addLog(const std::string& line) {
  std::lock_guard lock(mutex_);
  published_.log.push_back(line);
  while (published_.log.size() > 6) published_.log.pop_front();
}

void NetSession::setReady(bool ready) { readyRequest_ = ready ? 1 : 0; }

NetSession::View NetSession::view() const {
  std::lock_guard lock(mutex_);
  View v = published_;
  v.shown.alpha = tickFraction(lastPublish_, speed_, tickSeconds_);
  return v;
}

SessionView NetSession::sessionView() const { return view().shown; }

// The server sends scores, not contacts: a punch that landed is drawn at the
// attacker's glove nearest the defender in the snapshot that counted it.
void NetSession::noticeHits(const net::Snapshot& s, View& v) {
  for (int a = 0; a < 2; ++a) {
    const int d = 1 - a;
    const int landed = s.status.landed[a];
    if (landed > lastLanded_[a] && landed - lastLanded_[a] < 10) {
      try {
        hitWorld_->restore(s.state);
      } catch (const std::exception&) {
        break;  // not this scene's state: nothing to draw
      }
      Eigen::Vector3d best = Eigen::Vector3d::Zero();
      double nearest = INFINITY;
      for (size_t e = 0; e < hitWorld_->character(a).effectors.size(); ++e) {
        const Eigen::Vector3d glove = hitWorld_->effectorPosition(a, static_cast<int>(e));
        for (size_t b = 0; b < hitWorld_->character(d).bones.size(); ++b) {
          const double dist = (hitWorld_->bonePosition(d, static_cast<int>(b)) - glove).norm();
          if (dist < nearest) nearest = dist, best = glove;
        }
      }
      v.shown.hits.push_back({++hitSerial_, best, d, std::max(0.0, lastHealth_[d] - s.status.health[d])});
      if (v.shown.hits.size() > 8) v.shown.hits.erase(v.shown.hits.begin());
    }
    lastLanded_[a] = landed;
  }
  for (int c = 0; c < 2; ++c) lastHealth_[c] = s.status.health[c];
}

void NetSession::compareDrawn(const net::Snapshot& s, View& v) {
  auto it = drawn_.find(s.tick);
  if (it != drawn_.end() && v.slot >= 0) {
    const auto& chars = hitWorld_->def().characters;
    const size_t redBodies = chars[0].def.bones.size();
    const size_t first = v.slot == 0 ? redBodies : 0, count = chars[v.slot == 0 ? 1 : 0].def.bones.size();
    seenErrors_.push_back(net::worstPositionError(it->second, s.state, first, count));
    while (seenErrors_.size() > 300) seenErrors_.pop_front();
    std::vector<double> sorted(seenErrors_.begin(), seenErrors_.end());
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    v.seenErrorMm = 1000 * sorted[sorted.size() / 2];
    ++v.seenSamples;
  }
  drawn_.erase(drawn_.begin(), drawn_.upper_bound(s.tick));
}

void NetSession::loop() {
  uint64_t plans = 0;
  uint32_t lastSnapshotTick = UINT32_MAX;
  while (!quit_) {
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (server_) server_->update(now);
    if (int r = readyRequest_.exchange(-1); r >= 0) player_->setReady(r == 1);
    player_->update(now);
    // Publish the prediction when a tick was planned; a spectator (or a player
    // between matches) sees the snapshots themselves.
    const bool planned = player_->ticksPlanned() != plans;
    plans = player_->ticksPlanned();
    const auto& snap = player_->snapshot();
    const bool freshSnapshot = snap && snap->tick != lastSnapshotTick;
    if (snap) lastSnapshotTick = snap->tick;
    {
      std::lock_guard lock(mutex_);
      View& v = published_;
      if (planned || (freshSnapshot && player_->status() != NetPlayer::Status::Playing)) {
        WorldState next = planned ? player_->predicted().capture() : snap->state;
        if (smoother_) {
          next = smoother_->smooth(next, tickSeconds_);
          v.smoothingMm = 1000 * smoother_->offsetMeters();
        }
        v.shown.previous = v.shown.haveState ? v.shown.current : next;
        if (planned) {
          drawn_[player_->plannedTick()] = next;
          while (drawn_.size() > 120) drawn_.erase(drawn_.begin());
        }
        v.shown.current = std::move(next);
        v.shown.haveState = true;
        lastPublish_ = std::chrono::steady_clock::now();
      }
      v.status = player_->status();
      v.slot = player_->slot();
      v.shown.self = v.slot == 1 ? 1 : 0;
      v.lobby = player_->lobby();
      if (snap) v.shown.score = snap->status;
      if (snap && freshSnapshot) noticeHits(*snap, v), compareDrawn(*snap, v);
      v.shown.over = player_->matchOver().has_value();
      if (v.shown.over) v.shown.score = player_->matchOver()->status, v.overText = player_->matchOver()->text;
      if (player_->welcome()) {
        v.serverName = player_->welcome()->serverName;
        speed_ = player_->welcome()->gameSpeed;
      }
      v.refusal = player_->refusalText();
      v.failure = player_->failure();
      v.roundTripMs = player_->roundTripMs();
      v.tick = snap ? snap->tick : 0;
      v.lead = player_->lead();
      const NetPlayerStats& st = player_->stats();
      v.snapshotLoss = st.snapshots + st.snapshotsMissed > 0 ? double(st.snapshotsMissed) / double(st.snapshots + st.snapshotsMissed) : 0;
      if (!st.predictionError.empty()) {
        std::vector<double> recent(st.predictionError.end() - std::min<long>(30, static_cast<long>(st.predictionError.size())), st.predictionError.end());
        std::nth_element(recent.begin(), recent.begin() + static_cast<long>(recent.size() / 2), recent.end());
        v.correctionMm = 1000 * recent[recent.size() / 2];
      }
      if (server_ && v.slot >= 0) v.missedBySelf = server_->stats().missingInputs[v.slot];
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
}

}  // namespace sparring::client
