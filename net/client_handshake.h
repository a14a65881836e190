#pragma once
// The client's side of joining (server_connections.h has the server's): a Hello with a
// fresh nonce and a name cut to what the wire carries, then the Answer to the server's
// Challenge, given only to a server that proved it knows the password.
#include <map>
#include <optional>
#include <string>
#include <variant>

#include "net/join_password.h"
#include "net/messages.h"

namespace sparring::net {

// The longest prefix of `name` of at most kMaxNameLength bytes that ends on a whole
// UTF-8 character, with control characters replaced: what the Hello carries.
std::string wireName(const std::string& name);

class ClientHandshake {
 public:
  explicit ClientHandshake(std::string password = {}) : password_(std::move(password)) {}

  // The Hello for a new connection attempt: `hello` with a fresh nonce and its wire name.
  Hello start(Hello hello);
  struct Refusal {
    Reason reason;
    std::string text;
  };
  // What to send back, or why not to join this server (then send nothing).
  std::variant<Answer, Refusal> answer(const Challenge& challenge);

 private:
  std::string password_;
  Hello hello_;
  std::map<Salt, PasswordKey> keys_;  // by server salt: Argon2id once per server run
};

}  // namespace sparring::net
