#pragma once
// Private matches: a join is a run of CPace (cpace.h), a PAKE, keyed by the password.
//
// Neither a listener, nor a client, nor a server (anyone answering on the LAN) learns
// anything from a run to test password guesses against offline: each run is one online
// guess, which the server's per-host bucket limits. CPace's inputs: PRS is Argon2id of
// the password (libsodium's interactive limits) with the server's salt, drawn afresh
// each time it starts, so that the server keeps no password, only this run's key; CI
// names the protocol; sid is both sides' nonces; the server is party A (ADa its role),
// the client B (ADb the name it sent, so that a name changed on the way fails the run).
// Both confirm the key: the client's tag comes with its share in the Answer, the
// server's in a Confirm before its Welcome.
#include <array>
#include <cstdint>
#include <string>

#include "net/messages.h"

namespace sparring::net {

using PasswordKey = std::array<uint8_t, 32>;

// Throws std::runtime_error if libsodium cannot allocate Argon2id's memory.
PasswordKey passwordKey(const std::string& password, const Salt& salt);

// What a private server keeps of its password for a run: the salt and the key.
struct JoinSecret {
  Salt salt{};
  PasswordKey key{};
  // A fresh salt, and the password's key with it (Argon2id: 64 MiB, a tenth of a second).
  static JoinSecret derive(const std::string& password);
};

// One side of one join's CPace run.
class JoinPake {
 public:
  enum class Side { Server, Client };
  JoinPake(Side side, const PasswordKey& key, const Nonce& clientNonce, const Nonce& serverNonce, const std::string& clientName);
  ~JoinPake();
  JoinPake(const JoinPake&) = default;
  JoinPake& operator=(const JoinPake&) = default;

  const Share& share() const { return share_; }
  // The other side's share. False when it is no group element, or makes the secret
  // point the identity: the run must end there.
  bool receive(const Share& theirs);
  // After receive(): this side's confirmation tag, and whether the other's is right
  // (constant time). A wrong tag is a wrong password, or a message changed on the way.
  Tag tag() const;
  bool confirms(const Tag& theirs) const;

 private:
  Side side_;
  std::array<uint8_t, 32> scalar_{};
  Share share_{}, theirs_{};
  std::array<uint8_t, 2 * sizeof(Nonce)> sid_{};
  std::string ownData_, theirData_;  // CPace's associated data: the server's role, the client's name
  std::array<uint8_t, 64> macKey_{};
  bool received_ = false;
};

// Unpredictable values from the system's random source.
Nonce randomNonce();
Salt randomSalt();
uint64_t randomToken();  // never 0

constexpr size_t kMaxPasswordBytes = 1023;

// Wipes a password held in memory once its key is derived.
void forgetPassword(std::string& password);

// The password in a file's first line (trailing spaces and the newline dropped).
// Throws std::runtime_error naming the file if it cannot be read, the line is empty or
// longer than kMaxPasswordBytes (never cut: a cut password would fail without a word).
std::string readPasswordFile(const std::string& path);

}  // namespace sparring::net
