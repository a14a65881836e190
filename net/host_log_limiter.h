#pragma once
// Log lines about one remote host, rate-limited, so that one host's flood cannot bury
// the log (journald drops lines past its own rate): a burst, then one line per
// interval. What is held back is counted and told in one summary line, with the last
// line held, once the host's interval is over. Time is passed in.
#include <map>
#include <string>

#include "net/transport.h"

namespace sparring::net {

class HostLogLimiter {
 public:
  explicit HostLogLimiter(LogLine log, int burst = 5, double seconds = 10);

  void line(const std::string& host, const std::string& text, double now);
  // Tells the summaries that are due.
  void sweep(double now);
  long heldBack() const { return heldBack_; }  // lines held back so far, over all hosts
  size_t hostsRemembered() const { return hosts_.size(); }

 private:
  struct Host {
    double tokens = 0, at = 0;
    long held = 0;
    double heldSince = 0;
    std::string last;
  };
  void summarize(const std::string& host, Host& h, double now);

  LogLine log_;
  double burst_, seconds_;
  std::map<std::string, Host> hosts_;
  long heldBack_ = 0;
};

}  // namespace sparring::net
