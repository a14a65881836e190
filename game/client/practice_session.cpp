#include "game/client/practice_session.h"

#include <algorithm>
#include <ctime>
#include <filesystem>

namespace sparring::client {

PracticeSession::PracticeSession(const Content& content, double difficulty, int threads)
    : scene_(content.scene),
      local_(content.scene, content.rules, content.controller, content.controller, threads),
      ai_(kAi, content.controller.seed + 17, difficulty),
      settings_(underRules(content.controller, content.rules)),
      pendingSettings_(settings_),
      published_(content.rules),
      contentHash_(content.hash) {
  // Open with both guards up: half a second in the ready stance.
  local_.setPassive(0, true);
  local_.setPassive(1, true);
  for (int i = 0; i < 15; ++i) local_.tick();
  local_.setPassive(0, false);
  local_.setPassive(1, false);
  opening_ = local_.world().capture();
  ticksPerHorizon_ = local_.controller(kHuman).ticksPerHorizon();
  tickSeconds_ = local_.tickSeconds();
  shown_.haveState = true;
  shown_.self = kHuman;
  restartPending_ = true;
  applyPending();
}

PracticeSession::~PracticeSession() {
  quit_ = true;
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(replayMutex_);
  autosave();  // the match in progress
}

void PracticeSession::restart() { restartPending_ = true; }

void PracticeSession::restartFrom(const WorldState& state, const net::MatchStatus& score) {
  {
    std::lock_guard lock(mutex_);
    restartFrom_ = state;
    restartScore_ = score;
  }
  restartPending_ = true;
}

Replay PracticeSession::replay() const {
  std::lock_guard lock(replayMutex_);
  return recorder_.replay();
}

void PracticeSession::autosave() {
  namespace fs = std::filesystem;
  const Replay& r = recorder_.replay();
  if (autosaveDir_.empty() || r.ticks.size() < 30) return;  // under a second: nothing worth keeping
  try {
    fs::create_directories(autosaveDir_);
    const std::time_t t = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&t));
    saveReplay(r, (fs::path(autosaveDir_) / ("practice-" + std::string(stamp) + ".replay")).string());
    std::vector<fs::path> kept;
    for (const auto& e : fs::directory_iterator(autosaveDir_))
      if (e.path().filename().string().rfind("practice-", 0) == 0 && e.path().extension() == ".replay") kept.push_back(e.path());
    std::sort(kept.begin(), kept.end());  // the stamp sorts by time
    for (size_t i = 0; i + static_cast<size_t>(std::max(1, autosaveKeep_)) < kept.size(); ++i) fs::remove(kept[i]);
  } catch (const std::exception&) {
    // Keeping old practice matches is a convenience: a full disk must not stop the game.
  }
}

std::deque<PracticeSession::TickRecord> PracticeSession::history() const {
  std::lock_guard lock(mutex_);
  return history_;
}

ControllerOptions PracticeSession::humanSettings() const {
  std::lock_guard lock(mutex_);
  return pendingSettings_;
}

void PracticeSession::setHumanSettings(const ControllerOptions& s) {
  std::lock_guard lock(mutex_);
  pendingSettings_ = s;
  settingsPending_ = true;
}

PracticeSession::View PracticeSession::view() const {
  std::lock_guard lock(mutex_);
  View v{shown_, published_, !history_.empty() && history_.back().starved};
  v.shown.score = scoreOf(published_);
  v.shown.over = published_.over();
  if (thread_.joinable()) v.shown.alpha = tickFraction(lastTick_, speed_, tickSeconds_);  // threaded: from the wall clock
  return v;
}

SessionView PracticeSession::sessionView() const { return view().shown; }

// Simulation side: take what the render side asked for since the last tick.
void PracticeSession::applyPending() {
  if (restartPending_.exchange(false)) {
    WorldState from = opening_;
    std::optional<net::MatchStatus> score;
    {
      std::lock_guard lock(mutex_);
      if (restartFrom_) from = *restartFrom_, score = restartScore_;
      restartFrom_.reset();
    }
    local_.restart(from);
    if (score) local_.setScore(*score);
    {
      std::lock_guard lock(replayMutex_);
      autosave();  // the match that just ended
      recorder_.begin(local_.core(), contentHash_);
    }
    std::lock_guard lock(mutex_);
    shown_.previous = shown_.current = from;
    published_ = local_.referee();
    accumulator_ = 0;
    shown_.alpha = 1;
    shown_.path.clear();
    history_.clear();
  }
  local_.setCommand(kHuman, humanCommand());
  std::lock_guard lock(mutex_);
  if (settingsPending_) {
    local_.controller(kHuman).setSettings(pendingSettings_);
    ticksPerHorizon_ = local_.controller(kHuman).ticksPerHorizon();
    settingsPending_ = false;
  }
}

void PracticeSession::start() {
  lastTick_ = std::chrono::steady_clock::now();
  thread_ = std::thread([this] { loop(); });
}

void PracticeSession::loop() {
  using Clock = std::chrono::steady_clock;
  while (!quit_) {
    const double due = tickSeconds_ / speed_;
    const auto next = lastTick_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(due));
    if (paused_ || Clock::now() < next) {
      if (paused_) {
        std::lock_guard lock(mutex_);  // view() reads lastTick_
        lastTick_ = Clock::now();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    {
      // Behind by more than a tick (slow machine): slow the game rather than spiral.
      std::lock_guard lock(mutex_);
      lastTick_ = std::max(next, Clock::now() - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(due)));
    }
    tick();
  }
}

void PracticeSession::tick() {
  applyPending();
  // The wall time one tick gets at this speed, shared by the two controllers.
  const double tickWall = local_.tickSeconds() / speed_;
  for (int c = 0; c < 2; ++c) local_.controller(c).setBudget(0, std::clamp(0.4 * tickWall, 0.002, 0.25));
  local_.setCommand(kAi, local_.referee().over() ? BoxerCommand::ready() : ai_.decide(local_.world(), local_.tickSeconds()));
  const double before[2] = {local_.referee().health(0), local_.referee().health(1)};
  const std::vector<Hit> landed = local_.tick();
  {
    std::lock_guard lock(replayMutex_);
    recorder_.add(local_.core(), local_.lastActions(0), local_.lastActions(1));
  }
  WorldState state = local_.world().capture();
  BoxerController& human = local_.controller(kHuman);
  const TickStats& st = human.stats();
  // The commanded hand's predicted path (one more rollout of the chosen plan).
  std::vector<Eigen::Vector3d> path;
  human.evaluate(state, {}, shiftPlan(human.plan()), 0, &path);
  ++ticks_;

  std::lock_guard lock(mutex_);
  shown_.previous = std::move(shown_.current);
  shown_.current = std::move(state);
  published_ = local_.referee();
  for (const Hit& h : landed) {
    const int d = std::clamp(h.defender, 0, 1);
    shown_.hits.push_back({++hitSerial_, h.position, d, std::max(0.0, before[d] - published_.health(d))});
  }
  if (shown_.hits.size() > 8) shown_.hits.erase(shown_.hits.begin(), shown_.hits.end() - 8);
  shown_.path = std::move(path);
  history_.push_back({st.evaluations, st.bestCost, st.wallSeconds * 1e3, st.bestTerms,
                      st.deadlineReached && st.generations <= 1});
  if (history_.size() > 300) history_.pop_front();
}

int PracticeSession::update(double wallSeconds) {
  if (paused_) return 0;
  const double dt = local_.tickSeconds();
  accumulator_ += wallSeconds * speed_;
  int ran = 0;
  while (accumulator_ >= dt && ran < 2) {
    tick();
    accumulator_ -= dt;
    ++ran;
  }
  if (accumulator_ >= dt) accumulator_ = 0;  // behind: slow down rather than spiral
  std::lock_guard lock(mutex_);
  shown_.alpha = std::clamp(accumulator_ / dt, 0.0, 1.0);
  return ran;
}

}  // namespace sparring::client
