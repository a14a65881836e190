#include "game/net/ban_list.h"

#include <arpa/inet.h>

#include <fstream>
#include <stdexcept>

#include "net/enet_host.h"

namespace sparring {

BanList BanList::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the ban list " + path);
  BanList list;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    const auto first = line.find_first_not_of(" \t\r"), last = line.find_last_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const std::string host = line.substr(first, last - first + 1);
    in_addr parsed;
    if (inet_pton(AF_INET, host.c_str(), &parsed) != 1)
      throw std::runtime_error(path + ":" + std::to_string(number) + ": '" + host + "' is not an IPv4 address");
    char canonical[INET_ADDRSTRLEN];
    inet_ntop(AF_INET, &parsed, canonical, sizeof canonical);
    list.hosts_.insert(canonical);
  }
  return list;
}

bool BanList::contains(const std::string& address) const {
  return hosts_.count(net::addressHost(address)) > 0;
}

}  // namespace sparring
