#include "game/replay.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "game/match_core.h"
#include "game/net/net_common.h"
#include "net/stream.h"

namespace sparring {

namespace {

constexpr char kMagic[] = "SPARRING-REPLAY";  // 15 bytes, no terminator in the file
constexpr uint16_t kVersion = 1;
constexpr uint32_t kMaxTicks = kMaxReplayTicks;
constexpr double kMaxCoordinate = 1000;  // m and m/s, rad/s: no match state is anywhere near

// Why ODE must not be given this state (a file's opening or keyframe); empty if it may.
// serializeExact already refused NaN and infinities.
std::string stateProblem(const WorldState& s) {
  for (size_t i = 0; i < s.bodies.size(); ++i) {
    const BodyState& b = s.bodies[i];
    const double* q = b.quaternion;
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (std::abs(norm - 1) > 1e-6) return "body " + std::to_string(i) + " has a quaternion of length " + std::to_string(norm);
    for (int k = 0; k < 3; ++k)
      if (std::abs(b.position[k]) > kMaxCoordinate || std::abs(b.linearVelocity[k]) > kMaxCoordinate ||
          std::abs(b.angularVelocity[k]) > kMaxCoordinate)
        return "body " + std::to_string(i) + " is placed or moving beyond " + std::to_string(static_cast<int>(kMaxCoordinate)) + " (m, m/s, rad/s)";
  }
  for (double t : s.targets)
    if (std::abs(t) > 2 * M_PI) return "a target angle of " + std::to_string(t) + " rad";
  return {};
}
constexpr int kMaxBodies = 256, kMaxDofs = 256;

uint64_t fnv1a(const uint8_t* p, size_t n) {
  uint64_t h = 14695981039346656037ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

// Each serialize works for both directions (net/stream.h); false: short or out of range.
template <class S>
bool serialize(S& s, WorldState& w, const net::Shape& shape) {
  if (!net::serializeUint(s, w.stepCount) || !net::serializeUint(s, w.solverSeed)) return false;
  if constexpr (S::kReading) {
    w.bodies.assign(static_cast<size_t>(shape.bodies), BodyState{});
    w.targets.assign(static_cast<size_t>(shape.totalDofs()), 0.0);
  }
  if (static_cast<int>(w.bodies.size()) != shape.bodies || static_cast<int>(w.targets.size()) != shape.totalDofs()) return false;
  for (BodyState& b : w.bodies) {
    for (double& v : b.position) if (!net::serializeExact(s, v)) return false;
    for (double& v : b.quaternion) if (!net::serializeExact(s, v)) return false;
    for (double& v : b.rotation) if (!net::serializeExact(s, v)) return false;
    for (double& v : b.linearVelocity) if (!net::serializeExact(s, v)) return false;
    for (double& v : b.angularVelocity) if (!net::serializeExact(s, v)) return false;
  }
  for (double& v : w.targets) if (!net::serializeExact(s, v)) return false;
  return true;
}

template <class S>
bool serialize(S& s, net::MatchStatus& m) {
  for (int i = 0; i < 2; ++i)
    if (!net::serializeExact(s, m.health[i]) || !net::serializeUint(s, m.landed[i])) return false;
  return net::serializeUint(s, m.round) && net::serializeExact(s, m.roundTimeLeft) && net::serializeUint(s, m.outcome, 3) &&
         net::serializeInt32(s, m.winner, -1, 1);
}

// A side's targets for one tick: a flag (set or held), then the values if set.
template <class S>
bool serializeTargets(S& s, std::vector<double>& v, int count) {
  bool set = !v.empty();
  if (!net::serializeBool(s, set)) return false;
  if (!set) {
    v.clear();
    return true;
  }
  if constexpr (S::kReading) v.assign(static_cast<size_t>(count), 0.0);
  if (static_cast<int>(v.size()) != count) return false;
  for (double& x : v)
    if (!net::serializeExact(s, x)) return false;
  return true;
}

[[noreturn]] void fail(const std::string& name, const std::string& what) { throw ReplayError(name + ": " + what); }

}  // namespace

void ReplayRecorder::begin(const MatchCore& core, uint64_t contentHash, uint32_t keyframeEvery) {
  replay_ = Replay{};
  replay_.gameVersion = gameVersion();
  replay_.contentHash = contentHash;
  replay_.quantized = core.quantized();
  replay_.keyframeEvery = std::max<uint32_t>(1, keyframeEvery);
  replay_.shape = core.shape();
  replay_.rounds = core.rules().rounds;
  replay_.roundSeconds = core.rules().roundSeconds;
  replay_.opening = core.state();
  replay_.openingScore = core.status();
  replay_.final = replay_.openingScore;
  recording_ = true;
  full_ = false;
}

void ReplayRecorder::add(const MatchCore& core, std::span<const double> red, std::span<const double> blue) {
  if (!recording_ || full_) return;
  if (replay_.ticks.size() >= kMaxReplayTicks) {
    full_ = true;  // what a reader accepts; the replay ends here
    return;
  }
  ReplayTick t;
  t.targets[0].assign(red.begin(), red.end());
  t.targets[1].assign(blue.begin(), blue.end());
  // An empty side held its targets. That stays a hold: setting the held values again
  // would clamp a restored target that quantization put a hair past its limit.
  t.checksum = core.checksum();
  replay_.ticks.push_back(std::move(t));
  replay_.final = core.status();  // the score so far: a replay saved mid-match ends here
  if (core.tickCount() % replay_.keyframeEvery == 0) replay_.keyframes.push_back({core.tickCount(), core.state(), core.status()});
}

void ReplayRecorder::finish(const MatchCore& core, bool forfeit) {
  if (!full_) replay_.final = core.status();
  replay_.forfeit = forfeit;
  recording_ = false;
}

std::vector<uint8_t> encodeReplay(const Replay& replayIn) {
  Replay r = replayIn;  // serialize takes references
  net::WriteStream s;
  uint8_t magic[sizeof kMagic - 1];
  std::memcpy(magic, kMagic, sizeof magic);
  s.bytes(magic, sizeof magic);
  uint16_t version = kVersion;
  net::serializeUint(s, version);
  net::serializeString(s, r.gameVersion, net::kMaxTextLength);
  net::serializeUint(s, r.protocol);
  net::serializeUint(s, r.contentHash);
  net::serializeBool(s, r.quantized);
  net::serializeUint(s, r.keyframeEvery);
  uint16_t bodies = static_cast<uint16_t>(r.shape.bodies), dofs[2] = {static_cast<uint16_t>(r.shape.dofs[0]), static_cast<uint16_t>(r.shape.dofs[1])};
  net::serializeUint(s, bodies), net::serializeUint(s, dofs[0]), net::serializeUint(s, dofs[1]);
  net::serializeInt32(s, r.rounds, 0, 99);
  net::serializeExact(s, r.roundSeconds);
  serialize(s, r.opening, r.shape);
  serialize(s, r.openingScore);
  uint32_t ticks = static_cast<uint32_t>(r.ticks.size());
  net::serializeUint(s, ticks);
  for (ReplayTick& t : r.ticks) {
    for (int c = 0; c < 2; ++c) serializeTargets(s, t.targets[c], r.shape.dofs[c]);
    net::serializeUint(s, t.checksum);
  }
  uint32_t keyframes = static_cast<uint32_t>(r.keyframes.size());
  net::serializeUint(s, keyframes);
  for (ReplayKeyframe& k : r.keyframes) {
    net::serializeUint(s, k.tick);
    serialize(s, k.state, r.shape);
    serialize(s, k.status);
  }
  serialize(s, r.final);
  net::serializeBool(s, r.forfeit);
  uint64_t hash = fnv1a(s.data().data(), s.size());
  net::serializeUint(s, hash);
  return s.data();
}

void saveReplay(const Replay& replay, const std::string& path) {
  const std::vector<uint8_t> bytes = encodeReplay(replay);
  const std::string temporary = path + ".partial";
  // A leftover (or planted) temporary is removed, never followed: unlink takes a
  // symlink itself, and O_EXCL | O_NOFOLLOW refuse whatever appears in between.
  ::unlink(temporary.c_str());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) throw ReplayError(path + ": cannot write the replay (" + std::strerror(errno) + ")");
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = n < 0 ? std::strerror(errno) : "short write";
      ::close(fd);
      ::unlink(temporary.c_str());
      throw ReplayError(path + ": cannot write the replay (" + why + ")");
    }
    done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0) {
    ::unlink(temporary.c_str());
    throw ReplayError(path + ": cannot write the replay (" + std::strerror(errno) + ")");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw ReplayError(path + ": cannot write the replay (" + ec.message() + ")");
}

std::vector<std::string> pruneReplays(const std::string& dir, size_t keepFiles, uint64_t maxBytes, const std::string& spare) {
  struct File {
    std::filesystem::file_time_type written;
    std::string path;
    uint64_t bytes;
  };
  std::vector<File> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file(ec) || entry.is_symlink(ec) || name.rfind("match-", 0) != 0 ||
        entry.path().extension() != ".replay")
      continue;
    files.push_back({entry.last_write_time(ec), entry.path().string(), entry.file_size(ec)});
  }
  std::sort(files.begin(), files.end(), [](const File& a, const File& b) {
    return a.written != b.written ? a.written > b.written : a.path > b.path;  // newest first
  });
  std::vector<std::string> removed;
  uint64_t total = 0;
  size_t kept = 0;
  for (const File& f : files) {
    const bool fits = kept < keepFiles && total + f.bytes <= maxBytes;
    if (fits || f.path == spare) {
      ++kept;
      total += f.bytes;
      continue;
    }
    if (std::filesystem::remove(f.path, ec)) removed.push_back(f.path);
  }
  return removed;
}

Replay loadReplay(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReplayError(path + ": cannot open the file");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return decodeReplay(bytes, path);
}

Replay decodeReplay(const std::vector<uint8_t>& bytes, const std::string& name) {
  const size_t magic = sizeof kMagic - 1;
  if (bytes.size() < magic || std::memcmp(bytes.data(), kMagic, magic) != 0) fail(name, "not a Sparring replay");
  net::ReadStream s(std::span<const uint8_t>(bytes).subspan(magic));
  Replay r;
  uint16_t version = 0;
  if (!net::serializeUint(s, version)) fail(name, "truncated in the header");
  if (version != kVersion) fail(name, "replay format version " + std::to_string(version) + " (this build reads " + std::to_string(kVersion) + ")");
  uint16_t bodies = 0, dofs[2] = {0, 0};
  if (!net::serializeString(s, r.gameVersion, net::kMaxTextLength) || !net::serializeUint(s, r.protocol) ||
      !net::serializeUint(s, r.contentHash) || !net::serializeBool(s, r.quantized) || !net::serializeUint(s, r.keyframeEvery) ||
      !net::serializeUint(s, bodies, kMaxBodies) || !net::serializeUint(s, dofs[0], kMaxDofs) || !net::serializeUint(s, dofs[1], kMaxDofs))
    fail(name, "truncated or malformed header");
  r.shape.bodies = bodies, r.shape.dofs[0] = dofs[0], r.shape.dofs[1] = dofs[1];
  int32_t rounds = 0;
  if (!net::serializeInt32(s, rounds, 1, 99) || !net::serializeExact(s, r.roundSeconds) || r.roundSeconds <= 0)
    fail(name, "truncated or malformed header (rules)");
  r.rounds = rounds;
  // The trailing hash first: a corrupted byte anywhere is named as corruption, not as a
  // strange value that happens to be in range.
  const bool hashed = bytes.size() >= magic + 8 &&
                      fnv1a(bytes.data(), bytes.size() - 8) == [&] {
                        uint64_t h = 0;
                        for (int i = 0; i < 8; ++i) h |= static_cast<uint64_t>(bytes[bytes.size() - 8 + i]) << (8 * i);
                        return h;
                      }();
  if (!serialize(s, r.opening, r.shape) || !serialize(s, r.openingScore)) fail(name, "truncated in the opening state");
  if (const std::string why = stateProblem(r.opening); !why.empty()) fail(name, "the opening state cannot be played: " + why);
  uint32_t ticks = 0;
  if (!net::serializeUint(s, ticks, kMaxTicks)) fail(name, "truncated or malformed tick count");
  // Counts are checked against the bytes that are there before anything is allocated:
  // a tick is at least two flags and a checksum.
  constexpr size_t kMinTickBytes = 2 + 8;
  if (static_cast<uint64_t>(ticks) * kMinTickBytes > s.remaining())
    fail(name, "truncated: the header counts " + std::to_string(ticks) + " ticks, the file holds fewer");
  r.ticks.resize(ticks);
  for (uint32_t t = 0; t < ticks; ++t) {
    ReplayTick& k = r.ticks[t];
    if (!serializeTargets(s, k.targets[0], r.shape.dofs[0]) || !serializeTargets(s, k.targets[1], r.shape.dofs[1]) ||
        !net::serializeUint(s, k.checksum))
      fail(name, (hashed ? "malformed" : "truncated or corrupted") + std::string(" at tick ") + std::to_string(t) + " of " + std::to_string(ticks));
  }
  uint32_t keyframes = 0;
  if (!net::serializeUint(s, keyframes, ticks + 1)) fail(name, "truncated after the last tick");
  constexpr size_t kMinKeyframeBytes = 4 + 8;  // a tick and at least a checksum's worth of state
  if (static_cast<uint64_t>(keyframes) * kMinKeyframeBytes > s.remaining())
    fail(name, "truncated: the file counts " + std::to_string(keyframes) + " keyframes, it holds fewer");
  r.keyframes.resize(keyframes);
  for (uint32_t i = 0; i < keyframes; ++i) {
    ReplayKeyframe& k = r.keyframes[i];
    if (!net::serializeUint(s, k.tick, ticks) || !serialize(s, k.state, r.shape) || !serialize(s, k.status))
      fail(name, "truncated or corrupted in keyframe " + std::to_string(i) + " of " + std::to_string(keyframes));
    if (const std::string why = stateProblem(k.state); !why.empty())
      fail(name, "keyframe " + std::to_string(i) + " cannot be played: " + why);
    // A seek restores a keyframe as it is: it must be the recorded state of its tick.
    if (i > 0 && k.tick <= r.keyframes[i - 1].tick)
      fail(name, "keyframe " + std::to_string(i) + " (tick " + std::to_string(k.tick) + ") is out of order");
    const uint64_t recorded = k.tick == 0 ? hashState(r.opening) : r.ticks[k.tick - 1].checksum;
    if (hashState(k.state) != recorded)
      fail(name, "keyframe " + std::to_string(i) + " (tick " + std::to_string(k.tick) + ") is not the state recorded for its tick");
  }
  uint64_t hash = 0;
  if (!serialize(s, r.final) || !net::serializeBool(s, r.forfeit) || !net::serializeUint(s, hash)) fail(name, "truncated at the end");
  if (!s.atEnd()) fail(name, std::to_string(s.remaining()) + " bytes after the end of the replay");
  if (!hashed) fail(name, "corrupted (the file's own checksum does not match)");
  return r;
}

void startReplay(MatchCore& core, const Replay& r) {
  core.restart(r.opening);
  core.restore(r.opening, 0, r.openingScore);
}

MatchRules replayRules(const Replay& r, const MatchRules& contentRules) {
  MatchRules rules = contentRules;
  if (r.rounds > 0) rules.rounds = r.rounds;
  if (r.roundSeconds > 0) rules.roundSeconds = r.roundSeconds;
  return rules;
}

std::string replayIncompatibility(const Replay& r, const Content& content) {
  if (r.contentHash != content.hash) {
    char text[160];
    std::snprintf(text, sizeof text, "recorded with other content (hash %016llx; these assets are %016llx)",
                  static_cast<unsigned long long>(r.contentHash), static_cast<unsigned long long>(content.hash));
    return text;
  }
  if (r.gameVersion != gameVersion())
    return "recorded by Sparring " + r.gameVersion + "; this is " + gameVersion() + " (physics may differ between builds)";
  const net::Shape shape = MatchCore::shapeOf(World(content.scene));
  if (shape.bodies != r.shape.bodies || shape.dofs[0] != r.shape.dofs[0] || shape.dofs[1] != r.shape.dofs[1])
    return "its bodies and DOFs are not this scene's";
  return "";
}

ReplayVerification verifyReplay(const Replay& r, const Content& content) {
  ReplayVerification v;
  v.problem = replayIncompatibility(r, content);
  if (!v.ok()) return v;
  MatchCore core(content.scene, replayRules(r, content.rules), r.quantized ? Quantization::On : Quantization::Off);
  startReplay(core, r);
  size_t nextKeyframe = 0;
  for (uint32_t t = 0; t < r.ticks.size(); ++t) {
    core.tick(r.ticks[t].targets[0], r.ticks[t].targets[1]);
    if (core.checksum() != r.ticks[t].checksum) {
      v.problem = "the state after tick " + std::to_string(t) + " differs from the recorded one (checksum)";
      return v;
    }
    ++v.ticksChecked;
    while (nextKeyframe < r.keyframes.size() && r.keyframes[nextKeyframe].tick == core.tickCount()) {
      if (hashState(r.keyframes[nextKeyframe].state) != core.checksum()) {
        v.problem = "keyframe " + std::to_string(nextKeyframe) + " (tick " + std::to_string(core.tickCount()) + ") is not the simulated state";
        return v;
      }
      ++v.keyframesChecked, ++nextKeyframe;
    }
  }
  const net::MatchStatus end = core.status();
  if (end.health[0] != r.final.health[0] || end.health[1] != r.final.health[1] || end.landed[0] != r.final.landed[0] ||
      end.landed[1] != r.final.landed[1])
    v.problem = "the states match but the final score differs (other match rules?)";
  return v;
}

}  // namespace sparring
