#include "net/client_handshake.h"

#include "net/wire_text.h"

namespace sparring::net {

std::string wireName(const std::string& name) { return cleanedWireText(name, kMaxNameLength); }

Hello ClientHandshake::start(Hello hello) {
  hello.name = wireName(hello.name);
  hello.clientNonce = randomNonce();
  hello_ = hello;
  challenged_ = false;
  return hello_;
}

std::variant<Answer, ClientHandshake::Refusal> ClientHandshake::answer(const Challenge& c) {
  // One challenge per attempt: each costs an Argon2id run, so a server that sends them
  // again and again would keep the client busy.
  if (challenged_) return Refusal{Reason::BadHandshake, "the server sent a second challenge"};
  challenged_ = true;
  Answer a;
  a.serverNonce = c.serverNonce;
  if (!c.password) {
    if (!password_.empty() && !joinOpen_)
      return Refusal{Reason::WrongPassword,
                     "the server asks for no password, but one was given: it may not be the server you meant "
                     "(join it anyway with --join-open)"};
    return a;
  }
  if (password_.empty()) return Refusal{Reason::WrongPassword, "the server is private: it needs a password"};
  auto it = keys_.find(c.salt);
  if (it == keys_.end()) {
    if (keys_.size() >= kMaxKeys) keys_.clear();  // servers restarted again and again (or made to look so)
    it = keys_.emplace(c.salt, passwordKey(password_, c.salt)).first;
  }
  const PasswordKey& key = it->second;
  if (!sameProof(c.serverProof, serverProof(key, hello_.clientNonce, c.serverNonce)))
    return Refusal{Reason::WrongPassword,
                   "wrong password: the server could not prove that it knows this one (or it is not the server you meant)"};
  a.proof = clientProof(key, c.serverNonce, hello_.clientNonce, hello_.name);
  return a;
}

}  // namespace sparring::net
