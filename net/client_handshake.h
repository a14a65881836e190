#pragma once
// The client's side of joining (server_connections.h has the server's): a Hello with a
// fresh nonce and a name cut to what the wire carries, then the Answer to the server's
// Challenge (on a private server, this side of the CPace run, join_password.h), and on
// a private server the check of the server's Confirm before a Welcome is taken.
#include <map>
#include <optional>
#include <string>
#include <variant>

#include "net/join_password.h"
#include "net/messages.h"

namespace sparring::net {

// What the Hello carries of `name`: at most kMaxNameLength bytes, cut on a whole code
// point, each code point the wire refuses replaced by '?' (wire_text.h).
std::string wireName(const std::string& name);

class ClientHandshake {
 public:
  // joinOpen: with a password, still join a server that asks for none (otherwise a LAN
  // impostor that says it is open would get the player).
  explicit ClientHandshake(std::string password = {}, bool joinOpen = false)
      : password_(std::move(password)), joinOpen_(joinOpen) {}

  // The Hello for a new connection attempt: `hello` with a fresh nonce and its wire name.
  Hello start(Hello hello);
  struct Refusal {
    Reason reason;
    std::string text;
  };
  // What to send back, or why not to join this server (then send nothing). A second
  // challenge within one attempt is refused.
  std::variant<Answer, Refusal> answer(const Challenge& challenge);
  // A private server's key confirmation: nullopt if it proves the server ran CPace with
  // the same password, else why not to join.
  std::optional<Refusal> confirm(const Confirm& confirm);
  // Whether a Welcome may be taken in this attempt: the server was answered, and a
  // private one confirmed the key.
  bool mayJoin() const { return answered_ && (!pake_ || confirmed_); }

 private:
  static constexpr size_t kMaxKeys = 4;
  std::string password_;
  bool joinOpen_ = false;
  bool challenged_ = false, answered_ = false, confirmed_ = false;  // in this attempt
  Hello hello_;
  std::optional<JoinPake> pake_;  // this attempt's, on a private server
  std::map<Salt, PasswordKey> keys_;  // by server salt: Argon2id once per server run, at most kMaxKeys
};

}  // namespace sparring::net
