#include "net/messages.h"

#include <stdexcept>

#include "net/state_codec.h"
#include "net/stream.h"

namespace sparring::net {
namespace {

enum class Type : uint8_t { Hello = 1, Welcome, Refuse, LobbyStatus, Ready, Input, Snapshot, MatchOver, Challenge, Answer, Confirm };

template <class S, class E>
bool serializeEnum(S& s, E& e, uint8_t count) {
  uint8_t v = static_cast<uint8_t>(e);
  if (!serializeUint(s, v, count - 1)) return false;
  e = static_cast<E>(v);
  return true;
}

template <class S>
bool serialize(S& s, Hello& m, const Shape&) {
  return serializeUint(s, m.magic) && serializeUint(s, m.protocol) && serializeString(s, m.gameVersion, kMaxNameLength) &&
         serializeUint(s, m.contentHash) && serializeEnum(s, m.role, 2) && serializeUint(s, m.reconnectToken) &&
         serializeString(s, m.name, kMaxNameLength) && s.bytes(m.clientNonce.data(), m.clientNonce.size());
}

template <class S>
bool serialize(S& s, Welcome& m, const Shape&) {
  return serializeInt32(s, m.slot, -1, 1) && serializeUint(s, m.token) && serializeUint(s, m.tickHz, 240) &&
         serializeFloat(s, m.gameSpeed) && m.gameSpeed > 0 && m.gameSpeed <= 10 &&
         serializeUint(s, m.inputDelayTicks, 60) && serializeString(s, m.serverName, kMaxNameLength) &&
         serializeUint(s, m.serverRun);
}

template <class S>
bool serialize(S& s, Refuse& m, const Shape&) {
  return serializeEnum(s, m.reason, static_cast<uint8_t>(Reason::Count)) && serializeString(s, m.text, kMaxTextLength);
}

template <class S>
bool serialize(S& s, LobbyStatus& m, const Shape&) {
  if (!serializeEnum(s, m.phase, 3)) return false;
  for (int i = 0; i < 2; ++i)
    if (!serializeBool(s, m.occupied[i]) || !serializeBool(s, m.connected[i]) || !serializeBool(s, m.ready[i]) ||
        !serializeString(s, m.names[i], kMaxNameLength))
      return false;
  return serializeUint(s, m.spectators) && serializeUint(s, m.matchesPlayed);
}

template <class S>
bool serialize(S& s, Ready& m, const Shape&) { return serializeBool(s, m.ready); }

template <class S>
bool serialize(S& s, Challenge& m, const Shape&) {
  return s.bytes(m.serverNonce.data(), m.serverNonce.size()) && serializeBool(s, m.password) &&
         s.bytes(m.salt.data(), m.salt.size()) && s.bytes(m.share.data(), m.share.size());
}

template <class S>
bool serialize(S& s, Answer& m, const Shape&) {
  return s.bytes(m.serverNonce.data(), m.serverNonce.size()) && s.bytes(m.share.data(), m.share.size()) &&
         s.bytes(m.tag.data(), m.tag.size());
}

template <class S>
bool serialize(S& s, Confirm& m, const Shape&) { return s.bytes(m.tag.data(), m.tag.size()); }

template <class S>
bool serializePlan(S& s, PlanWire& p, int dofs) {
  if (!serializeBool(s, p.present)) return false;
  if (!p.present) return true;
  return serializeUint(s, p.tick) && serializeUint(s, p.knotTicks, 60) && p.knotTicks >= 1 &&
         serializeUint(s, p.phase, p.knotTicks - 1) && serializeAngles(s, p.previous, dofs) &&
         serializeAngles(s, p.origin, dofs) && serializeAngles(s, p.knots, 3 * static_cast<size_t>(dofs));
}

template <class S>
bool serializeCommand(S& s, CommandWire& c) {
  return serializeUint(s, c.type, 3) && serializeUint(s, c.hand, 1) && serializeInt32(s, c.targetBone, -1, 255) &&
         serializeInt32(s, c.point[0], -kCommandRange, kCommandRange) && serializeInt32(s, c.point[1], -kCommandRange, kCommandRange) &&
         serializeInt32(s, c.point[2], -kCommandRange, kCommandRange);
}

// An Input's actions are for the sender's boxer; both boxers of a scene have the
// same DOF count in every scene we ship, and the server checks the sender's.
template <class S>
bool serialize(S& s, Input& m, const Shape& shape) {
  const int dofs = shape.dofs[0];
  uint8_t count = static_cast<uint8_t>(m.actions.size());
  if (!serializeUint(s, m.firstTick) || !serializeUint(s, count, kMaxInputsPerPacket) || count == 0) return false;
  if constexpr (S::kReading) m.actions.resize(count);
  for (auto& a : m.actions)
    if (!serializeAngles(s, a, dofs)) return false;
  return serializePlan(s, m.plan, dofs) && serializeCommand(s, m.command);
}

template <class S>
bool serializeStatus(S& s, MatchStatus& m) {
  return serializeFloat(s, m.health[0]) && serializeFloat(s, m.health[1]) && serializeUint(s, m.round, 99) &&
         serializeFloat(s, m.roundTimeLeft) && serializeUint(s, m.landed[0]) && serializeUint(s, m.landed[1]) &&
         serializeUint(s, m.outcome, 3) && serializeInt32(s, m.winner, -1, 1);
}

template <class S>
bool serialize(S& s, Snapshot& m, const Shape& shape) {
  if (!serializeUint(s, m.match) || !serializeUint(s, m.tick) || !serializeEnum(s, m.phase, 3) || !serializeStatus(s, m.status)) return false;
  for (int i = 0; i < 2; ++i)
    if (!serializeUint(s, m.newestInput[i]) || !serializeInt32(s, m.inputSlack[i], -kMaxInputSlack, kMaxInputSlack) ||
        !serializePlan(s, m.plans[i], shape.dofs[i]) || !serializeCommand(s, m.commands[i]))
      return false;
  return serializeState(s, m.state, shape) && serializeUint(s, m.checksum);
}

template <class S>
bool serialize(S& s, MatchOver& m, const Shape&) {
  return serializeStatus(s, m.status) && serializeBool(s, m.forfeit) && serializeString(s, m.text, kMaxTextLength);
}

template <class T> constexpr Type typeOf();
template <> constexpr Type typeOf<Hello>() { return Type::Hello; }
template <> constexpr Type typeOf<Welcome>() { return Type::Welcome; }
template <> constexpr Type typeOf<Refuse>() { return Type::Refuse; }
template <> constexpr Type typeOf<LobbyStatus>() { return Type::LobbyStatus; }
template <> constexpr Type typeOf<Ready>() { return Type::Ready; }
template <> constexpr Type typeOf<Input>() { return Type::Input; }
template <> constexpr Type typeOf<Snapshot>() { return Type::Snapshot; }
template <> constexpr Type typeOf<MatchOver>() { return Type::MatchOver; }
template <> constexpr Type typeOf<Challenge>() { return Type::Challenge; }
template <> constexpr Type typeOf<Answer>() { return Type::Answer; }
template <> constexpr Type typeOf<Confirm>() { return Type::Confirm; }

template <class T>
std::optional<Message> read(ReadStream& r, const Shape& shape, std::string* error) {
  T m;
  if (!serialize(r, m, shape)) {
    if (error) *error = "malformed or truncated message";
    return std::nullopt;
  }
  if (!r.atEnd()) {
    if (error) *error = "trailing bytes after the message";
    return std::nullopt;
  }
  return Message(std::move(m));
}

}  // namespace

const char* reasonText(Reason r) {
  switch (r) {
    case Reason::None: return "no reason given";
    case Reason::ProtocolMismatch: return "protocol version mismatch";
    case Reason::GameMismatch: return "game version mismatch";
    case Reason::ContentMismatch: return "different scene or rules files";
    case Reason::MatchFull: return "the match is full and spectators are not allowed";
    case Reason::BadHandshake: return "malformed handshake";
    case Reason::HandshakeTimeout: return "no handshake within the time limit";
    case Reason::Flooding: return "too many packets";
    case Reason::ServerShutdown: return "the server is shutting down";
    case Reason::ClientQuit: return "the client quit";
    case Reason::WrongPassword: return "wrong password";
    case Reason::Banned: return "this address is banned";
    case Reason::Count: break;
  }
  return "unknown reason";
}

std::vector<uint8_t> encode(const Message& message, const Shape& shape) {
  WriteStream w;
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        uint8_t type = static_cast<uint8_t>(typeOf<T>());
        serializeUint(w, type);
        T copy = m;  // serialize() takes a mutable reference for both directions
        // Our own messages are valid by construction; one that is not is a bug here.
        if (!serialize(w, copy, shape)) throw std::logic_error("encode: message of type " + std::to_string(type) + " does not fit the protocol");
      },
      message);
  return std::move(w.data());
}

std::optional<Message> decode(std::span<const uint8_t> bytes, const Shape& shape, std::string* error) {
  if (bytes.size() > kMaxPacketBytes) {
    if (error) *error = "packet too large";
    return std::nullopt;
  }
  ReadStream r(bytes);
  uint8_t type = 0;
  if (!serializeUint(r, type)) {
    if (error) *error = "empty packet";
    return std::nullopt;
  }
  switch (static_cast<Type>(type)) {
    case Type::Hello: return read<Hello>(r, shape, error);
    case Type::Welcome: return read<Welcome>(r, shape, error);
    case Type::Refuse: return read<Refuse>(r, shape, error);
    case Type::LobbyStatus: return read<LobbyStatus>(r, shape, error);
    case Type::Ready: return read<Ready>(r, shape, error);
    case Type::Input: return read<Input>(r, shape, error);
    case Type::Snapshot: return read<Snapshot>(r, shape, error);
    case Type::MatchOver: return read<MatchOver>(r, shape, error);
    case Type::Challenge: return read<Challenge>(r, shape, error);
    case Type::Answer: return read<Answer>(r, shape, error);
    case Type::Confirm: return read<Confirm>(r, shape, error);
  }
  if (error) *error = "unknown message type " + std::to_string(type);
  return std::nullopt;
}

}  // namespace sparring::net
