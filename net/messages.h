#pragma once
// The Sparring protocol: every message with its one serialize() (see stream.h), and
// encode/decode of whole packets. A packet is one message: a type byte, the fields,
// nothing after them. Readers know the scene's shape (bodies, DOFs), so every length
// on the wire is checked against what the scene allows.
//
// Channels: control messages (handshake, lobby, match over) are reliable on channel 0;
// inputs are unreliable on channel 1 (each carries the last few ticks, so a loss costs
// nothing); snapshots are unreliable on channel 2, under the MTU.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "engine/world_state.h"

namespace sparring::net {

constexpr uint32_t kProtocolMagic = 0x47525053;  // "SPRG"
// 2: Challenge and Answer; 3: every join answers a challenge, salted mutual password proofs;
// 4: inputs and snapshots carry each player's command; 5: a private join is a CPace run
// (a PAKE: shares in Challenge and Answer, key confirmation both ways, Confirm)
constexpr uint16_t kProtocolVersion = 5;
constexpr int kMaxInputsPerPacket = 8;
constexpr size_t kMaxNameLength = 32;
constexpr size_t kMaxTextLength = 160;
constexpr int32_t kMaxInputSlack = 1000000;  // ticks, either way
constexpr size_t kMaxPacketBytes = 4096;     // anything larger is hostile
constexpr size_t kSnapshotBudgetBytes = 1200;

enum Channel : uint8_t { kControlChannel = 0, kInputChannel = 1, kSnapshotChannel = 2, kChannelCount = 3 };

// What the reader knows from its own copy of the scene.
struct Shape {
  int bodies = 0;
  int dofs[2] = {0, 0};
  int totalDofs() const { return dofs[0] + dofs[1]; }
};

enum class Role : uint8_t { Player = 0, Spectator = 1 };
enum class Phase : uint8_t { Lobby = 0, Running = 1, Over = 2 };

// Why a peer was refused or disconnected; also ENet's disconnect data.
enum class Reason : uint8_t {
  None = 0, ProtocolMismatch, GameMismatch, ContentMismatch, MatchFull, BadHandshake,
  HandshakeTimeout, Flooding, ServerShutdown, ClientQuit, WrongPassword, Banned, Count
};
const char* reasonText(Reason r);

using Nonce = std::array<uint8_t, 16>;
using Salt = std::array<uint8_t, 16>;
using Share = std::array<uint8_t, 32>;  // a CPace share: a ristretto255 element (join_password.h)
using Tag = std::array<uint8_t, 64>;    // a CPace key confirmation tag

struct Hello {
  uint32_t magic = kProtocolMagic;
  uint16_t protocol = kProtocolVersion;
  std::string gameVersion;
  uint64_t contentHash = 0;      // the scene and rules this peer simulates
  Role role = Role::Player;
  uint64_t reconnectToken = 0;   // from an earlier Welcome: take back that slot
  std::string name;              // at most kMaxNameLength bytes: the server sees no more
  Nonce clientNonce{};           // fresh per connection: half of a private join's session id
};

struct Welcome {
  int32_t slot = -1;             // 0 red, 1 blue, -1 spectator
  uint64_t token = 0;            // for reconnecting to this slot
  uint16_t tickHz = 0;           // the rules' tick rate (always sent; 0 is no rate)
  double gameSpeed = 1.0;
  uint16_t inputDelayTicks = 2;
  std::string serverName;
  uint64_t serverRun = 0;        // drawn when the server starts: a client back after a restart knows it
};

struct Refuse {
  Reason reason = Reason::None;
  std::string text;
};

// The server's answer to every acceptable Hello. Echoing the nonce proves the client
// receives at the address it sent from (no Welcome, and no snapshots, to a spoofed
// one). A private server also sends its salt and its CPace share (join_password.h); the
// client answers with its own share and tag, and the server confirms a right one.
struct Challenge {
  Nonce serverNonce{};
  bool password = false;
  Salt salt{};
  Share share{};                 // zeros on an open server
};

struct Answer {
  Nonce serverNonce{};           // the Challenge's, echoed
  Share share{};                 // the client's CPace share and tag; zeros on an open server
  Tag tag{};
};

// A private server's key confirmation, before its Welcome: the client joins no server
// that did not send a right one.
struct Confirm {
  Tag tag{};
};

struct LobbyStatus {
  Phase phase = Phase::Lobby;
  bool occupied[2] = {false, false};
  bool connected[2] = {false, false};
  bool ready[2] = {false, false};
  std::string names[2];
  uint16_t spectators = 0;
  uint16_t matchesPlayed = 0;
};

struct Ready {
  bool ready = true;
};

// A boxer's plan (controllers/target_spline.h) as of control tick `tick`.
struct PlanWire {
  bool present = false;
  uint32_t tick = 0;
  uint8_t knotTicks = 6;
  uint8_t phase = 0;
  std::vector<double> previous, origin, knots;  // dofs, dofs, 3 x dofs
};

// A player's high-level command as its controller reads it (controllers/boxer_command.h):
// the type, the hand, the opponent's bone a punch aims at, and the point (a world point,
// or a punch's offset in that bone's frame) in steps of kCommandStep. The bone is only
// bounded here: a reader checks it against its scene.
constexpr double kCommandStep = 1e-4;      // m
constexpr int32_t kCommandRange = 100000;  // steps: +-10 m
struct CommandWire {
  uint8_t type = 0;         // CommandType: 0 ready, 1 move hand, 2 punch, 3 guard
  uint8_t hand = 0;         // 0 left, 1 right
  int32_t targetBone = -1;  // -1: none
  int32_t point[3] = {0, 0, 0};
  bool operator==(const CommandWire&) const = default;
};

// A player's targets for ticks firstTick .. firstTick + count - 1, its newest plan, and
// the command that plan was made for.
struct Input {
  uint32_t firstTick = 0;
  std::vector<std::vector<double>> actions;     // 1..kMaxInputsPerPacket, dofs each
  PlanWire plan;
  CommandWire command;
};

struct MatchStatus {
  double health[2] = {0, 0};
  uint8_t round = 1;
  double roundTimeLeft = 0;
  uint16_t landed[2] = {0, 0};
  uint8_t outcome = 0;           // MatchOutcome
  int32_t winner = -1;
};

// The authoritative state after `tick` ticks. The state is quantized (state_codec.h);
// the server continues from the quantized state itself, so a client restoring it has
// the server's state bit for bit, and `checksum` (hashState of it) proves it.
struct Snapshot {
  uint16_t match = 0;                 // which match of this server (ticks restart at 0 in each)
  uint32_t tick = 0;
  Phase phase = Phase::Running;
  MatchStatus status;
  uint32_t newestInput[2] = {0, 0};   // newest input tick the server holds per player
  int32_t inputSlack[2] = {0, 0};     // ticks that input arrived ahead of its use (negative: late), within +-kMaxInputSlack
  PlanWire plans[2];
  CommandWire commands[2];            // the command each plan was made for
  WorldState state;
  uint64_t checksum = 0;
};

struct MatchOver {
  MatchStatus status;
  bool forfeit = false;
  std::string text;
};

using Message = std::variant<Hello, Welcome, Refuse, LobbyStatus, Ready, Input, Snapshot, MatchOver, Challenge, Answer, Confirm>;

std::vector<uint8_t> encode(const Message& m, const Shape& shape);
// The message if `bytes` are exactly one valid message; else nullopt and why.
std::optional<Message> decode(std::span<const uint8_t> bytes, const Shape& shape, std::string* error = nullptr);

}  // namespace sparring::net
