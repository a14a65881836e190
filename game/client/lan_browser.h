#pragma once
// The Join screen's list of servers: a status query (net/status_query.h) broadcast on
// the local network and sent to this machine, answered within a second, in the
// background so that the menu keeps drawing. Headless, so that tests can drive it.
#include <future>
#include <string>
#include <vector>

#include "net/status_query.h"

namespace sparring {

class LanBrowser {
 public:
  // Starts a search on `port` unless one is under way; the old list stays until it ends.
  void refresh(uint16_t port, double seconds = 0.8);
  // Takes the finished search's answers; true when the list changed.
  bool poll();
  bool searching() const { return pending_.valid(); }
  bool searched() const { return searched_; }
  const std::vector<net::FoundServer>& servers() const { return servers_; }
  const std::string& error() const { return error_; }

 private:
  std::future<std::vector<net::FoundServer>> pending_;
  std::vector<net::FoundServer> servers_;
  std::string error_;
  bool searched_ = false;
};

// One server answering both on loopback and on a LAN address is listed once (loopback).
std::vector<net::FoundServer> withoutDuplicates(std::vector<net::FoundServer> found);

}  // namespace sparring
