#pragma once
// The server's ban list: IPv4 addresses, one per line, '#' starts a comment. Read at
// start (a bad file stops the server) and again on SIGHUP (a bad file is reported and
// the old list kept).
#include <set>
#include <string>
#include <string_view>

namespace sparring::net {

class BanList {
 public:
  // Throws std::runtime_error naming the file and line of the first bad entry.
  static BanList load(const std::string& path);
  // The same for text already read; `name` names it in errors.
  static BanList parse(std::string_view text, const std::string& name);
  // `address` is "a.b.c.d" or "a.b.c.d:port".
  bool contains(const std::string& address) const;
  size_t size() const { return hosts_.size(); }

 private:
  std::set<std::string> hosts_;
};

}  // namespace sparring::net
