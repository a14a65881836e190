#pragma once
// The plan commitment's flags, declared once for the benches and the bot. Each given flag
// overrides that field of the controller settings' commitment; the rest stay the file's.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "controllers/boxer_settings.h"

namespace sparring {

struct CommitmentFlags {
  std::optional<CommitmentMode> mode;
  std::optional<int> ticks;
  std::optional<double> weight, margin, releaseMeters;
  std::optional<bool> followLink;

  bool any() const { return mode || ticks || weight || margin || releaseMeters || followLink; }
  CommitmentOptions over(CommitmentOptions c) const {
    if (mode) c.mode = *mode;
    if (ticks) c.ticks = *ticks;
    if (weight) c.weight = *weight;
    if (margin) c.margin = *margin;
    if (releaseMeters) c.releaseMeters = *releaseMeters;
    if (followLink) c.followLink = *followLink;
    return c;
  }
};

inline void addCommitmentFlags(CLI::App& cmd, CommitmentFlags& f) {
  cmd.add_option_function<std::string>("--commitment", [&f](const std::string& v) { f.mode = parseCommitmentMode(v); },
                                       "Plan commitment: off, deviation, margin or freeze (default: the controller settings')")
      ->check(CLI::IsMember({"off", "deviation", "margin", "freeze"}));
  cmd.add_option_function<int>("--commit-ticks", [&f](int v) { f.ticks = v; },
                               "Ticks ahead the commitment covers (the ticks a peer predicts from an older plan)")
      ->check(CLI::Range(1, 60));
  cmd.add_option_function<bool>("--commit-follow-link", [&f](bool v) { f.followLink = v; },
                                "A networked player sets the commitment's ticks from its link (true) or keeps --commit-ticks (false)");
  cmd.add_option_function<double>("--commit-weight", [&f](double v) { f.weight = v; },
                                  "deviation: cost per rad^2 of target change against the continued plan")
      ->check(CLI::Range(0.0, 1e6));
  cmd.add_option_function<double>("--commit-margin", [&f](double v) { f.margin = v; },
                                  "margin: the share of the continued plan's cost a switch must save")
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option_function<double>("--release-m", [&f](double v) { f.releaseMeters = v; },
                                  "A command target moved further than this (m) in a tick releases the commitment")
      ->check(CLI::Range(0.001, 2.0));
}

}  // namespace sparring
