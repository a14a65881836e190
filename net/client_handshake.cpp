#include "net/client_handshake.h"

#include "net/wire_text.h"

namespace sparring::net {

std::string wireName(const std::string& name) { return cleanedWireText(name, kMaxNameLength); }

Hello ClientHandshake::start(Hello hello) {
  hello.name = wireName(hello.name);
  hello.clientNonce = randomNonce();
  hello_ = hello;
  challenged_ = answered_ = confirmed_ = false;
  pake_.reset();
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
    answered_ = true;
    return a;
  }
  if (password_.empty()) return Refusal{Reason::WrongPassword, "the server is private: it needs a password"};
  auto it = keys_.find(c.salt);
  if (it == keys_.end()) {
    if (keys_.size() >= kMaxKeys) keys_.clear();  // servers restarted again and again (or made to look so)
    it = keys_.emplace(c.salt, passwordKey(password_, c.salt)).first;
  }
  pake_.emplace(JoinPake::Side::Client, it->second, hello_.clientNonce, c.serverNonce, hello_.name);
  if (!pake_->receive(c.share)) return Refusal{Reason::BadHandshake, "the server's password share is not valid"};
  a.share = pake_->share();
  a.tag = pake_->tag();
  answered_ = true;
  return a;
}

std::optional<ClientHandshake::Refusal> ClientHandshake::confirm(const Confirm& c) {
  if (!pake_ || !answered_ || confirmed_) return Refusal{Reason::BadHandshake, "the server confirmed a password it was not asked for"};
  if (!pake_->confirms(c.tag))
    return Refusal{Reason::WrongPassword,
                   "the server could not prove that it knows this password (or it is not the server you meant)"};
  confirmed_ = true;
  return std::nullopt;
}

}  // namespace sparring::net
