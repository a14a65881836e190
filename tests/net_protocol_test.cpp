// The wire format: every message survives a round trip, every malformed packet is
// refused without a crash, snapshots fit the MTU, and a quantized state restores bit
// for bit.
#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "controllers/boxer_settings.h"
#include "game/ai_commander.h"
#include "game/match_core.h"
#include "game/net/wire_commands.h"
#include "net/client_handshake.h"
#include "net/join_password.h"
#include "net/messages.h"
#include "net/state_codec.h"
#include "net/wire_text.h"
#include "net_samples.h"
#include "test_files.h"

using namespace sparring;

namespace {

MatchCore ringSimulation(int ticks) {
  MatchCore sim(loadScene(assetPath("scenes/ring.json")), loadMatchRules(assetPath("rules/match.json")), Quantization::On);
  // Move the boxers so that the state has velocities and non-trivial orientations.
  std::vector<double> a(sim.world().dofCount(0)), b(sim.world().dofCount(1));
  for (int t = 0; t < ticks; ++t) {
    for (size_t d = 0; d < a.size(); ++d) a[d] = 0.8 * std::sin(0.2 * t + d);
    for (size_t d = 0; d < b.size(); ++d) b[d] = 0.8 * std::cos(0.15 * t + d);
    sim.tick(a, b);
  }
  return sim;
}

std::vector<uint8_t> heapCopy(const std::vector<uint8_t>& v, size_t n) {
  return std::vector<uint8_t>(v.begin(), v.begin() + static_cast<long>(n));  // exact size: ASan sees over-reads
}

}  // namespace

TEST_CASE("every message survives a round trip byte for byte", "[protocol]") {
  const MatchCore sim = ringSimulation(20);
  for (const net::Message& m : test::sampleMessages(sim)) {
    const auto bytes = net::encode(m, sim.shape());
    std::string error;
    auto back = net::decode(bytes, sim.shape(), &error);
    INFO("message type " << int(bytes[0]) << ": " << error);
    REQUIRE(back);
    CHECK(back->index() == m.index());
    CHECK(net::encode(*back, sim.shape()) == bytes);
  }
}

namespace {
// Encode then decode one message of type T.
template <class T>
T roundTrip(const T& m, const net::Shape& shape) {
  const auto back = net::decode(net::encode(m, shape), shape);
  REQUIRE(back);
  REQUIRE(std::holds_alternative<T>(*back));
  return std::get<T>(*back);
}
// A plan with every field away from its default; angles on the wire's grid.
net::PlanWire distinctPlan(int dofs, uint32_t tick) {
  net::PlanWire p;
  p.present = true;
  p.tick = tick;
  p.knotTicks = 7;
  p.phase = 5;
  for (int d = 0; d < dofs; ++d) p.previous.push_back((d - 3) * 10 * net::kAngleStep), p.origin.push_back(d * 7 * net::kAngleStep);
  for (int k = 0; k < 3 * dofs; ++k) p.knots.push_back((k % 11 - 5) * 13 * net::kAngleStep);
  return p;
}
void checkPlan(const net::PlanWire& got, const net::PlanWire& want) {
  CHECK(got.present == want.present);
  CHECK(got.tick == want.tick);
  CHECK(got.knotTicks == want.knotTicks);
  CHECK(got.phase == want.phase);
  REQUIRE(got.knots.size() == want.knots.size());
  for (size_t i = 0; i < want.knots.size(); ++i) CHECK(got.knots[i] == Approx(want.knots[i]).margin(1e-12));
  for (size_t i = 0; i < want.origin.size(); ++i) CHECK(got.origin[i] == Approx(want.origin[i]).margin(1e-12));
  for (size_t i = 0; i < want.previous.size(); ++i) CHECK(got.previous[i] == Approx(want.previous[i]).margin(1e-12));
}
void checkStatus(const net::MatchStatus& got) {  // the values of distinctStatus()
  CHECK(got.health[0] == 62.5f);
  CHECK(got.health[1] == 12.25f);
  CHECK(got.round == 3);
  CHECK(got.roundTimeLeft == 41.5f);
  CHECK(got.landed[0] == 17);
  CHECK(got.landed[1] == 300);
  CHECK(got.outcome == 2);
  CHECK(got.winner == 1);
}
net::MatchStatus distinctStatus() {
  net::MatchStatus m;
  m.health[0] = 62.5, m.health[1] = 12.25, m.round = 3, m.roundTimeLeft = 41.5;
  m.landed[0] = 17, m.landed[1] = 300, m.outcome = 2, m.winner = 1;
  return m;
}
}  // namespace

TEST_CASE("decoded messages keep their fields", "[protocol]") {
  // Every field of every message set here, away from its default, and checked against
  // these literals (not against serialize()'s own output).
  const MatchCore sim = ringSimulation(20);
  const net::Shape& shape = sim.shape();
  SECTION("hello") {
    net::Hello m;
    m.magic = 0x01020304, m.protocol = 9, m.gameVersion = "7.8.9", m.contentHash = 0xfedcba9876543210ull;
    m.role = net::Role::Spectator, m.reconnectToken = 0x1122334455667788ull, m.name = "bob";
    const auto got = roundTrip(m, shape);
    CHECK(got.magic == 0x01020304u);
    CHECK(got.protocol == 9);
    CHECK(got.gameVersion == "7.8.9");
    CHECK(got.contentHash == 0xfedcba9876543210ull);
    CHECK(got.role == net::Role::Spectator);
    CHECK(got.reconnectToken == 0x1122334455667788ull);
    CHECK(got.name == "bob");
  }
  SECTION("welcome") {
    net::Welcome m;
    m.slot = 1, m.token = 0xabcdef0123ull, m.tickHz = 60, m.gameSpeed = 0.25, m.inputDelayTicks = 5, m.serverName = "arena";
    const auto got = roundTrip(m, shape);
    CHECK(got.slot == 1);
    CHECK(got.token == 0xabcdef0123ull);
    CHECK(got.tickHz == 60);
    CHECK(got.gameSpeed == 0.25);
    CHECK(got.inputDelayTicks == 5);
    CHECK(got.serverName == "arena");
    m.slot = -1;
    CHECK(roundTrip(m, shape).slot == -1);
  }
  SECTION("refuse") {
    const auto got = roundTrip(net::Refuse{net::Reason::MatchFull, "full"}, shape);
    CHECK(got.reason == net::Reason::MatchFull);
    CHECK(got.text == "full");
  }
  SECTION("lobby") {
    net::LobbyStatus m;
    m.phase = net::Phase::Over;
    m.occupied[0] = true, m.occupied[1] = false, m.connected[0] = false, m.connected[1] = true;
    m.ready[0] = false, m.ready[1] = true, m.names[0] = "red one", m.names[1] = "blue two";
    m.spectators = 7, m.matchesPlayed = 1234;
    const auto got = roundTrip(m, shape);
    CHECK(got.phase == net::Phase::Over);
    CHECK(got.occupied[0]);
    CHECK_FALSE(got.occupied[1]);
    CHECK_FALSE(got.connected[0]);
    CHECK(got.connected[1]);
    CHECK_FALSE(got.ready[0]);
    CHECK(got.ready[1]);
    CHECK(got.names[0] == "red one");
    CHECK(got.names[1] == "blue two");
    CHECK(got.spectators == 7);
    CHECK(got.matchesPlayed == 1234);
  }
  SECTION("ready") {
    CHECK_FALSE(roundTrip(net::Ready{false}, shape).ready);
    CHECK(roundTrip(net::Ready{true}, shape).ready);
  }
  SECTION("input") {
    net::Input m;
    m.firstTick = 4000000000u;
    for (int i = 0; i < 3; ++i) m.actions.push_back(std::vector<double>(shape.dofs[0], (i + 1) * 20 * net::kAngleStep));
    m.plan = distinctPlan(shape.dofs[0], 4000000002u);
    m.command = {2, 1, 17, {-100000, 12345, 100000}};
    const auto got = roundTrip(m, shape);
    CHECK(got.firstTick == 4000000000u);
    CHECK(got.command == net::CommandWire{2, 1, 17, {-100000, 12345, 100000}});
    REQUIRE(got.actions.size() == 3);
    for (int i = 0; i < 3; ++i)
      for (double a : got.actions[i]) CHECK(a == Approx((i + 1) * 20 * net::kAngleStep).margin(1e-12));
    checkPlan(got.plan, m.plan);
    m.plan = net::PlanWire{};  // no plan
    CHECK_FALSE(roundTrip(m, shape).plan.present);
  }
  SECTION("snapshot") {
    net::Snapshot m;
    m.match = 65000, m.tick = 123456, m.phase = net::Phase::Over, m.status = distinctStatus();
    m.newestInput[0] = 123460, m.newestInput[1] = 123458, m.inputSlack[0] = 4, m.inputSlack[1] = -9;
    m.plans[0] = distinctPlan(shape.dofs[0], 123455);
    m.commands[0] = {1, 0, -1, {4500, -3000, 13500}};
    m.commands[1] = {3, 1, -1, {0, 0, 0}};
    m.state = sim.state();
    m.checksum = 0x0badc0ffee0ddf00ull;
    const auto got = roundTrip(m, shape);
    CHECK(got.match == 65000);
    CHECK(got.tick == 123456);
    CHECK(got.phase == net::Phase::Over);
    checkStatus(got.status);
    CHECK(got.newestInput[0] == 123460);
    CHECK(got.newestInput[1] == 123458);
    CHECK(got.inputSlack[0] == 4);
    CHECK(got.inputSlack[1] == -9);
    checkPlan(got.plans[0], m.plans[0]);
    CHECK_FALSE(got.plans[1].present);
    CHECK(got.commands[0] == m.commands[0]);
    CHECK(got.commands[1] == m.commands[1]);
    CHECK(hashState(got.state) == sim.checksum());  // the server's (quantized) state, bit for bit
    CHECK(got.checksum == 0x0badc0ffee0ddf00ull);
  }
  SECTION("match over") {
    net::MatchOver m;
    m.status = distinctStatus();
    m.forfeit = true;
    m.text = "red wins by forfeit";
    const auto got = roundTrip(m, shape);
    checkStatus(got.status);
    CHECK(got.forfeit);
    CHECK(got.text == "red wins by forfeit");
  }
}

TEST_CASE("a command crosses the wire as the controller reads it, and a hostile one is no command", "[protocol]") {
  const BoxerCommand move = BoxerCommand::moveHand(1, Eigen::Vector3d(0.43219, -0.2, 1.35));
  const BoxerCommand got = commandFromWire(commandToWire(move), 12);
  CHECK(got.type == CommandType::MoveHand);
  CHECK(got.hand == 1);
  CHECK(got.targetBone == -1);
  CHECK((got.point - move.point).norm() < net::kCommandStep);
  const BoxerCommand punch = commandFromWire(commandToWire(BoxerCommand::punch(0, 7, Eigen::Vector3d(0.01, 0, -0.02))), 12);
  CHECK(punch.type == CommandType::Punch);
  CHECK(punch.targetBone == 7);
  CHECK(punch.point.z() == Approx(-0.02).margin(net::kCommandStep));
  CHECK(commandFromWire(commandToWire(BoxerCommand::guard()), 12).type == CommandType::Guard);
  // A punch at a bone the punched boxer lacks, and a point beyond the wire's reach.
  CHECK(commandFromWire(commandToWire(BoxerCommand::punch(0, 12)), 12).type == CommandType::Ready);
  BoxerCommand far = BoxerCommand::moveHand(0, Eigen::Vector3d(50, std::nan(""), -50));
  const net::CommandWire w = commandToWire(far);
  CHECK(w.point[0] == net::kCommandRange);
  CHECK(w.point[1] == 0);
  CHECK(w.point[2] == -net::kCommandRange);
}

TEST_CASE("a snapshot with both plans fits under the MTU budget", "[protocol]") {
  const MatchCore sim = ringSimulation(30);
  const auto bytes = net::encode(test::sampleMessages(sim)[6], sim.shape());
  INFO("snapshot bytes: " << bytes.size());
  CHECK(bytes.size() <= net::kSnapshotBudgetBytes);
}

TEST_CASE("truncated or extended packets are refused", "[protocol]") {
  const MatchCore sim = ringSimulation(5);
  for (const net::Message& m : test::sampleMessages(sim)) {
    const auto bytes = net::encode(m, sim.shape());
    for (size_t n = 0; n < bytes.size(); ++n) {
      INFO("type " << int(bytes[0]) << " cut to " << n << " of " << bytes.size());
      CHECK_FALSE(net::decode(heapCopy(bytes, n), sim.shape()));
    }
    auto longer = bytes;
    longer.push_back(0);
    std::string error;
    CHECK_FALSE(net::decode(longer, sim.shape(), &error));
    CHECK(error == "trailing bytes after the message");
  }
}

TEST_CASE("out-of-range fields are refused", "[protocol]") {
  const MatchCore sim = ringSimulation(5);
  const net::Shape& shape = sim.shape();
  SECTION("too many actions in an input") {
    net::Input in;
    in.actions.assign(net::kMaxInputsPerPacket, std::vector<double>(shape.dofs[0], 0.0));
    auto bytes = net::encode(in, shape);
    REQUIRE(net::decode(bytes, shape));
    bytes[5] = net::kMaxInputsPerPacket + 1;  // type, firstTick (4), count
    CHECK_FALSE(net::decode(bytes, shape));
  }
  SECTION("an input for another number of DOFs") {
    net::Input in;
    in.actions.assign(1, std::vector<double>(shape.dofs[0], 0.0));
    auto bytes = net::encode(in, shape);
    bytes.erase(bytes.begin() + 6, bytes.begin() + 8);  // one angle fewer: a boxer with dofs - 1
    CHECK_FALSE(net::decode(bytes, shape));
  }
  SECTION("a command of an unknown type or hand, or with a point out of range") {
    net::Input in;
    in.actions.assign(1, std::vector<double>(shape.dofs[0], 0.0));
    in.command = {2, 1, 5, {0, 0, 0}};
    const auto bytes = net::encode(in, shape);
    REQUIRE(net::decode(bytes, shape));
    const size_t at = bytes.size() - 18;  // type, hand, bone (4), point (3 x 4): the Input's last field
    auto bad = bytes;
    bad[at] = 4;
    CHECK_FALSE(net::decode(bad, shape));
    bad = bytes;
    bad[at + 1] = 2;
    CHECK_FALSE(net::decode(bad, shape));
    bad = bytes;
    const int32_t far = net::kCommandRange + 1;
    std::memcpy(&bad[bytes.size() - 4], &far, 4);
    CHECK_FALSE(net::decode(bad, shape));
  }
    SECTION("a NaN in a float field") {
    auto bytes = net::encode(net::Welcome{}, shape);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(&bytes[15], &nan, 4);  // type, slot (4), token (8), tick rate (2), then the game speed
    CHECK_FALSE(net::decode(bytes, shape));
    net::Welcome w;
    w.gameSpeed = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(net::encode(w, shape), std::logic_error);  // and we never send one
  }
  SECTION("an unknown message type or reason") {
    CHECK_FALSE(net::decode(std::vector<uint8_t>{0x7f, 0, 0}, shape));
    auto bytes = net::encode(net::Refuse{net::Reason::MatchFull, "full"}, shape);
    bytes[1] = static_cast<uint8_t>(net::Reason::Count);
    CHECK_FALSE(net::decode(bytes, shape));
  }
  SECTION("control characters in a name (it goes into the server's log)") {
    net::Hello h;
    h.name = "evil\nname";
    CHECK_FALSE(net::decode(net::encode(h, shape), shape));
  }
  SECTION("a name that is not clean UTF-8: invalid, overlong, a surrogate, C1, a bidi override") {
    for (const char* bad : {"caf\xe9", "\xc0\xaf", "\xed\xa0\x80", "x\xc2\x85y", "abc\xe2\x80\xaegpj.exe", "\xe2\x81\xa6x"}) {
      net::Hello h;
      h.name = bad;
      INFO("name bytes '" << bad << "'");
      CHECK_FALSE(net::decode(net::encode(h, shape), shape));
      CHECK_FALSE(net::isCleanWireText(bad));
    }
    net::Hello h;
    h.name = "Zo\xc3\xab \xe6\x9d\xb1\xe4\xba\xac \xf0\x9f\xa5\x8a";  // Zoe with a diaeresis, Tokyo, a boxing glove
    auto got = net::decode(net::encode(h, shape), shape);
    REQUIRE(got);
    CHECK(std::get<net::Hello>(*got).name == h.name);
  }
  SECTION("a packet over the size limit") {
    std::vector<uint8_t> big(net::kMaxPacketBytes + 1, 0);
    std::string error;
    CHECK_FALSE(net::decode(big, shape, &error));
    CHECK(error == "packet too large");
  }
}

TEST_CASE("random bytes never crash the decoder", "[protocol]") {
  const MatchCore sim = ringSimulation(5);
  const auto samples = test::sampleMessages(sim);
  std::mt19937_64 rng(5);
  long accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    // Half pure noise, half a valid message with a few bytes flipped.
    std::vector<uint8_t> bytes;
    if (i % 2) {
      bytes.resize(rng() % 1400);
      for (auto& b : bytes) b = static_cast<uint8_t>(rng());
    } else {
      bytes = net::encode(samples[rng() % samples.size()], sim.shape());
      for (int k = 0; k < 3; ++k) bytes[rng() % bytes.size()] ^= static_cast<uint8_t>(1 + rng() % 255);
    }
    auto m = net::decode(heapCopy(bytes, bytes.size()), sim.shape());
    if (m) {
      ++accepted;
      CHECK(net::encode(*m, sim.shape()).size() <= net::kMaxPacketBytes);
    }
  }
  SUCCEED("accepted " << accepted << " of 20000 mutated packets as valid messages");
}

TEST_CASE("the fuzz corpus replays without a crash", "[protocol]") {
  const MatchCore sim = ringSimulation(5);
  const std::filesystem::path dir = std::filesystem::path(test::testDataPath("fuzz/decode"));
  REQUIRE(std::filesystem::is_directory(dir));
  int files = 0, valid = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ++files;
    valid += net::decode(bytes, sim.shape()).has_value();
  }
  CHECK(files >= 8);
  CHECK(valid >= 8);  // the seeds: one valid message of each type
}

// Writes the seed corpus (run by hand: sparring-tests "[.corpus]"). The fuzzer grows it.
TEST_CASE("write the fuzz seed corpus", "[.corpus]") {
  const MatchCore sim = ringSimulation(5);
  const std::filesystem::path dir = std::filesystem::path(test::testDataPath("fuzz/decode"));
  std::filesystem::create_directories(dir);
  int i = 0;
  for (const net::Message& m : test::sampleMessages(sim)) {
    const auto bytes = net::encode(m, sim.shape());
    std::ofstream(dir / ("seed-" + std::to_string(i++)), std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<long>(bytes.size()));
  }
}

TEST_CASE("a quantized state restores bit for bit and stays close to the exact one", "[protocol]") {
  World world(loadScene(assetPath("scenes/ring.json")));
  const net::Shape shape = MatchCore::shapeOf(world);
  std::vector<double> a(world.dofCount(0));
  for (int s = 0; s < 40; ++s) {
    for (size_t d = 0; d < a.size(); ++d) a[d] = 1.0 * std::sin(0.1 * s + d);
    world.setTargets(0, a);
    world.step();
  }
  const WorldState exact = world.capture();
  const WorldState q = net::quantizeState(exact, shape).value();
  world.restore(q);
  CHECK(hashState(world.capture()) == hashState(q));
  CHECK(hashState(net::quantizeState(q, shape).value()) == hashState(q));  // quantizing twice changes nothing
  const net::StateError e = net::stateError(exact, q);
  CHECK(e.position < 1e-6);
  CHECK(e.orientation < 1e-4);
  CHECK(e.linearVelocity <= 0.5e-3 * std::sqrt(3.0) + 1e-12);
  CHECK(e.angularVelocity <= 2.5e-3 * std::sqrt(3.0) + 1e-12);
  CHECK(e.target <= net::kAngleStep / 2 + 1e-12);
}

TEST_CASE("quantizing is idempotent even where two quaternion components tie", "[protocol][determinism]") {
  // A body turned 90 degrees about an axis has two equal largest components. The server
  // continues from the decoded state and sends it encoded again: if that gave other
  // bytes, a client on a perfect link would report a divergence (4 in 10 such bodies did).
  World world(loadScene(assetPath("scenes/ring.json")));
  const net::Shape shape = MatchCore::shapeOf(world);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> tiny(-1e-5, 1e-5), other(-0.3, 0.3);
  std::uniform_int_distribution<int> pick(0, 3);
  int changed = 0;
  double worst = 0;
  for (int trial = 0; trial < 500; ++trial) {
    WorldState s = world.capture();
    for (BodyState& b : s.bodies) {
      const int i = pick(rng), j = (i + 1 + pick(rng) % 3) % 4;
      double q[4] = {other(rng), other(rng), other(rng), other(rng)};
      q[i] = 1 + tiny(rng);
      q[j] = (trial % 2 ? -1 : 1) + tiny(rng);
      const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      for (int k = 0; k < 4; ++k) b.quaternion[k] = q[k] / n;
    }
    const WorldState once = net::quantizeState(s, shape).value();
    if (hashState(net::quantizeState(once, shape).value()) != hashState(once)) ++changed;
    worst = std::max(worst, net::stateError(s, once).orientation);
  }
  CHECK(changed == 0);
  CHECK(worst < 1e-4);  // the tie-break costs at most a quantum or two
}

TEST_CASE("the match simulation is a pure function of the targets", "[protocol]") {
  const MatchCore a = ringSimulation(60), b = ringSimulation(60);
  CHECK(a.checksum() == b.checksum());
  MatchCore c = ringSimulation(60);
  c.rematch();
  CHECK(c.tickCount() == 0);
  CHECK(c.checksum() == ringSimulation(0).checksum());
}

TEST_CASE("a client that restores a snapshot hashes to the server's checksum at every tick", "[protocol][determinism]") {
  // What NetPlayer does with each snapshot: decode, restore into its own world, hash
  // what the world then holds. Any state that restore() does not reproduce bit for bit
  // (ODE renormalizes quaternions) would count as a divergence on a perfect link.
  MatchCore sim(loadScene(assetPath("scenes/ring.json")), loadMatchRules(assetPath("rules/match.json")), Quantization::On);
  World client(loadScene(assetPath("scenes/ring.json")));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-1.2, 1.2);
  std::vector<double> a(sim.world().dofCount(0)), b(sim.world().dofCount(1));
  int mismatches = 0;
  for (int t = 0; t < 3000; ++t) {
    if (t % 6 == 0) {
      for (double& x : a) x = angle(rng);
      for (double& x : b) x = angle(rng);
    }
    sim.tick(a, b);
    client.restore(net::quantizeState(sim.state(), sim.shape()).value());  // encoded and decoded again, as sent
    if (hashState(client.capture()) != sim.checksum()) ++mismatches;
    // Then it predicts ahead with its own guesses, as a client does between snapshots.
    client.setTargets(0, b);
    client.setTargets(1, a);
    for (int k = 0; k < 4; ++k) client.step();
  }
  CHECK(mismatches == 0);
}

TEST_CASE("a join's CPace run agrees only on one password, salt, session and name, and each side's tag is its own", "[protocol][password]") {
  using Side = net::JoinPake::Side;
  const net::Salt salt = net::randomSalt(), otherSalt = net::randomSalt();
  const net::PasswordKey key = net::passwordKey("correct horse battery staple", salt);
  CHECK(key == net::passwordKey("correct horse battery staple", salt));  // the client derives the server's key
  CHECK(key != net::passwordKey("correct horse battery staple", otherSalt));  // another server run, another key
  CHECK(key != net::passwordKey("correct horse battery stapler", salt));
  const net::Nonce client = net::randomNonce(), server = net::randomNonce();
  // A run: the server's share in the Challenge, the client's share and tag back, the server's tag.
  auto run = [&](const net::PasswordKey& clientKey, const net::Nonce& clientServerNonce, const std::string& clientName) {
    net::JoinPake s(Side::Server, key, client, server, "ann");
    net::JoinPake c(Side::Client, clientKey, client, clientServerNonce, clientName);
    REQUIRE(c.receive(s.share()));
    REQUIRE(s.receive(c.share()));
    const bool serverTakes = s.confirms(c.tag()), clientTakes = c.confirms(s.tag());
    CHECK(serverTakes == clientTakes);
    // A side never takes its own tag back (no reflection).
    CHECK_FALSE(s.confirms(s.tag()));
    CHECK_FALSE(c.confirms(c.tag()));
    return serverTakes;
  };
  CHECK(run(key, server, "ann"));
  CHECK_FALSE(run(net::passwordKey("correct horse battery stapler", salt), server, "ann"));
  CHECK_FALSE(run(net::passwordKey("correct horse battery staple", otherSalt), server, "ann"));
  CHECK_FALSE(run(key, net::randomNonce(), "ann"));  // another session
  CHECK_FALSE(run(key, server, "bob"));              // a name changed on the way
  // Shares are fresh each run, and a share that is no group element ends the run.
  net::JoinPake a(Side::Server, key, client, server, "ann"), b(Side::Server, key, client, server, "ann");
  CHECK(a.share() != b.share());
  net::Share junk{};
  CHECK_FALSE(a.receive(junk));
  junk.fill(0xff);
  CHECK_FALSE(a.receive(junk));
  CHECK_FALSE(a.confirms(net::Tag{}));
  CHECK(client != server);
  CHECK(net::randomToken() != net::randomToken());
  const auto dir = std::filesystem::temp_directory_path() / "sparring-password-test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "good") << "s3cret  \n second line is ignored\n";
  std::ofstream(dir / "empty") << "\n";
  CHECK(net::readPasswordFile((dir / "good").string()) == "s3cret");
  std::ofstream(dir / "long") << std::string(net::kMaxPasswordBytes, 'p') << "\n";
  std::ofstream(dir / "too-long") << std::string(net::kMaxPasswordBytes + 1, 'p') << "\n";
  CHECK(net::readPasswordFile((dir / "long").string()).size() == net::kMaxPasswordBytes);
  CHECK_THROWS_WITH(net::readPasswordFile((dir / "too-long").string()), Catch::Contains("longer than 1023 bytes"));
  CHECK_THROWS_WITH(net::readPasswordFile((dir / "empty").string()), Catch::Contains("empty") || Catch::Contains("no password"));
  CHECK_THROWS_WITH(net::readPasswordFile((dir / "missing").string()), Catch::Contains("cannot read"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("a name is cut on a whole code point and quoted in logs so that it cannot forge a field", "[protocol]") {
  const std::string glove = "\xf0\x9f\xa5\x8a";  // four bytes
  std::string name(30, 'a');
  name += glove;  // 34 bytes: the wire takes 32
  net::Hello h;
  h.name = name;
  const net::Shape shape = ringSimulation(1).shape();
  auto got = net::decode(net::encode(h, shape), shape);
  REQUIRE(got);
  CHECK(std::get<net::Hello>(*got).name == std::string(30, 'a'));
  CHECK(net::quotedForLog("x\" (203.0.113.9:1") == "\"x\\\" (203.0.113.9:1\"");
  CHECK(net::quotedForLog("back\\slash") == "\"back\\\\slash\"");
}

TEST_CASE("a client answers one challenge per attempt, joins a private server only once it confirms the key, and with a password refuses a server that asks for none", "[protocol][password]") {
  const std::string password = "correct horse battery staple";
  const net::Salt salt = net::randomSalt();
  const net::PasswordKey key = net::passwordKey(password, salt);
  std::optional<net::JoinPake> server;
  auto challengeFor = [&](const net::Hello& hello, const net::PasswordKey& serverKey) {
    net::Challenge c;
    c.serverNonce = net::randomNonce();
    c.password = true;
    c.salt = salt;
    server.emplace(net::JoinPake::Side::Server, serverKey, hello.clientNonce, c.serverNonce, hello.name);
    c.share = server->share();
    return c;
  };
  SECTION("a second challenge in one attempt is refused, a new attempt is answered") {
    net::ClientHandshake h(password);
    net::Hello hello = h.start({});
    CHECK(std::holds_alternative<net::Answer>(h.answer(challengeFor(hello, key))));
    auto again = h.answer(challengeFor(hello, key));
    REQUIRE(std::holds_alternative<net::ClientHandshake::Refusal>(again));
    CHECK_THAT(std::get<net::ClientHandshake::Refusal>(again).text, Catch::Contains("second challenge"));
    hello = h.start({});
    CHECK(std::holds_alternative<net::Answer>(h.answer(challengeFor(hello, key))));
  }
  SECTION("the server's tag is checked before a Welcome may be taken") {
    net::ClientHandshake h(password);
    net::Hello hello = h.start({});
    hello.name = "ann";
    hello = h.start(hello);
    auto reply = h.answer(challengeFor(hello, key));
    REQUIRE(std::holds_alternative<net::Answer>(reply));
    CHECK_FALSE(h.mayJoin());  // no Welcome before the Confirm
    const net::Answer& a = std::get<net::Answer>(reply);
    REQUIRE(server->receive(a.share));
    REQUIRE(server->confirms(a.tag));
    CHECK(h.confirm(net::Confirm{net::Tag{}}).has_value());  // a made-up tag
    CHECK_FALSE(h.mayJoin());
    CHECK_FALSE(h.confirm(net::Confirm{server->tag()}).has_value());
    CHECK(h.mayJoin());
    CHECK(h.confirm(net::Confirm{server->tag()}).has_value());  // once only
  }
  SECTION("a server that does not know the password cannot confirm, and learns only that one guess was wrong") {
    net::ClientHandshake h(password);
    net::Hello hello = h.start({});
    const net::PasswordKey guess = net::passwordKey("password1", salt);
    auto reply = h.answer(challengeFor(hello, guess));
    REQUIRE(std::holds_alternative<net::Answer>(reply));
    const net::Answer& a = std::get<net::Answer>(reply);
    REQUIRE(server->receive(a.share));
    CHECK_FALSE(server->confirms(a.tag));
    auto refusal = h.confirm(net::Confirm{server->tag()});
    REQUIRE(refusal.has_value());
    CHECK(refusal->reason == net::Reason::WrongPassword);
    CHECK_FALSE(h.mayJoin());
  }
  SECTION("a server share that is no group element is refused") {
    net::ClientHandshake h(password);
    net::Hello hello = h.start({});
    net::Challenge c = challengeFor(hello, key);
    c.share.fill(0);
    CHECK(std::holds_alternative<net::ClientHandshake::Refusal>(h.answer(c)));
  }
  SECTION("an open server: refused with a password unless asked, joined without one") {
    net::Challenge open;
    open.serverNonce = net::randomNonce();
    net::ClientHandshake withPassword(password);
    withPassword.start({});
    auto reply = withPassword.answer(open);
    REQUIRE(std::holds_alternative<net::ClientHandshake::Refusal>(reply));
    CHECK_THAT(std::get<net::ClientHandshake::Refusal>(reply).text, Catch::Contains("--join-open"));
    net::ClientHandshake anyway(password, /*joinOpen=*/true);
    anyway.start({});
    CHECK(std::holds_alternative<net::Answer>(anyway.answer(open)));
    net::ClientHandshake none;
    none.start({});
    CHECK_FALSE(none.mayJoin());
    CHECK(std::holds_alternative<net::Answer>(none.answer(open)));
    CHECK(none.mayJoin());  // an open server sends no Confirm
  }
  SECTION("the name the Hello carries is clean and cut on a code point") {
    net::ClientHandshake h;
    net::Hello hello;
    hello.name = "a\xe2\x80\xae" "b\x01" "c\xff";  // a bidi override, a control, an invalid byte
    CHECK(h.start(hello).name == "a?b?c?");
    hello.name = std::string(31, 'x') + "\xc3\xab";
    CHECK(h.start(hello).name == std::string(31, 'x'));
  }
}
