#pragma once
// The options many commands share, declared once: each flag's name, help and range live
// here, and a command binds it to the field that uses the value (whose default stays
// the field's own, shown by --help). `what` says what the value means to that command.
#include <CLI/CLI.hpp>
#include <string>

namespace sparring::cli {

// --seed: where the command's random draws start; the same seed gives the same bits.
template <class Seed>
CLI::Option* addSeed(CLI::App& cmd, Seed& seed, const std::string& what = "Seed") {
  return cmd.add_option("--seed", seed, what)->capture_default_str();
}

// --threads: worker threads; results are the same at any count. minimum 0 lets a
// command take 0 as "all cores".
inline CLI::Option* addThreads(CLI::App& cmd, int& threads, const std::string& what = "Worker threads", int minimum = 1) {
  return cmd.add_option("--threads", threads, what)->capture_default_str()->check(CLI::Range(minimum, 256));
}

// --out: the file or run directory the command writes; required unless it has a default.
inline CLI::Option* addOut(CLI::App& cmd, std::string& out, const std::string& what, bool required = true) {
  CLI::Option* o = cmd.add_option("--out", out, what);
  return required ? o->required() : o->capture_default_str();
}

// --resume: continue the run in --out from its checkpoint.
inline CLI::Option* addResume(CLI::App& cmd, bool& resume, const std::string& what = "Continue the run in --out from its checkpoint") {
  return cmd.add_flag("--resume", resume, what);
}

// --assets: where the characters, scenes, envs and settings are.
inline CLI::Option* addAssets(CLI::App& cmd, std::string& assets) {
  return cmd.add_option("--assets", assets, "Assets folder (default: $SPARRING_ASSETS, else the source tree's)")
      ->capture_default_str();
}

}  // namespace sparring::cli
