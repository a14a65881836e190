#include "net/ban_list.h"

#include <arpa/inet.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "net/transport.h"

namespace sparring::net {

BanList BanList::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the ban list " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), path);
}

BanList BanList::parse(std::string_view text, const std::string& name) {
  BanList list;
  int number = 0;
  while (!text.empty()) {
    ++number;
    const size_t end = text.find('\n');
    std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    if (auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    const auto first = line.find_first_not_of(" \t\r"), last = line.find_last_not_of(" \t\r");
    if (first == std::string_view::npos) continue;
    const std::string host(line.substr(first, last - first + 1));
    in_addr parsed;
    if (host.size() > INET_ADDRSTRLEN || host.find('\0') != std::string::npos ||
        inet_pton(AF_INET, host.c_str(), &parsed) != 1) {
      std::string shown = host.substr(0, 40);
      for (char& c : shown)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
      throw std::runtime_error(name + ":" + std::to_string(number) + ": '" + shown + "' is not an IPv4 address");
    }
    char canonical[INET_ADDRSTRLEN];
    inet_ntop(AF_INET, &parsed, canonical, sizeof canonical);
    list.hosts_.insert(canonical);
  }
  return list;
}

bool BanList::contains(const std::string& address) const { return hosts_.count(addressHost(address)) > 0; }

}  // namespace sparring::net
