#include "game/client/client_report.h"

#include <cstdio>
#include <fstream>

namespace sparring::client {

nlohmann::json clientReport(const ClientRun& run, const PracticeSession& practice, const ClientSession& active,
                            const NetSession::View* net) {
  nlohmann::json commands = nlohmann::json::array();
  for (const auto& c : active.commandsReceived()) commands.push_back(commandName(c.type));
  const PracticeSession::View pv = practice.view();
  nlohmann::json r = {{"frames", run.frames},
                      {"ticks", practice.ticks()},
                      {"commands_received", commands},
                      {"red_punches_landed", pv.referee.punchesLanded(0)},
                      {"blue_punches_landed", pv.referee.punchesLanded(1)},
                      {"red_health", pv.referee.health(0)},
                      {"blue_health", pv.referee.health(1)},
                      {"median_frame_ms", run.medianFrameSeconds * 1e3},
                      {"wall_seconds", run.wallSeconds},
                      {"hit_frames", run.hitFrames},
                      {"sound", run.sound},
                      {"lan_servers", nlohmann::json::array()}};
  for (const auto& f : run.lanServers) r["lan_servers"].push_back({{"address", f.address}, {"name", f.status.name}});
  if (net) {
    const net::MatchStatus& s = net->shown.score;
    r["net_status"] = statusName(net->status);
    r["net_slot"] = net->slot;
    r["net_health"] = {s.health[0], s.health[1]};
    r["net_punches_landed"] = {s.landed[0], s.landed[1]};
    r["net_match_over"] = net->shown.over;
    r["net_round_time_left"] = s.roundTimeLeft;
    r["net_tick"] = net->tick;
    r["net_correction_mm"] = net->correctionMm;
    r["net_seen_error_mm"] = net->seenErrorMm;
    r["net_seen_samples"] = net->seenSamples;
    r["net_smoothing_mm"] = net->smoothingMm;
    r["net_lead"] = net->lead;
    r["net_round_trip_ms"] = net->roundTripMs;
  }
  return r;
}

bool writeClientReport(const std::string& path, const nlohmann::json& report) {
  std::ofstream out(path);
  out << report.dump(2) << "\n";
  if (out) return true;
  std::fprintf(stderr, "sparring: cannot write the report %s\n", path.c_str());
  return false;
}

}  // namespace sparring::client
