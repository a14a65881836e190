#pragma once
// The options of `sparring-lab train`, declared once each: the CLI option (--NAME), the
// config.json key (NAME with '_' for '-'), the help text, the check a value must pass,
// which algorithms read it, and whether `grid --vary NAME=...` may sweep it. The CLI,
// config.json (written and read back) and grid all iterate this table, so they cannot
// drift apart. A default is written once, in the struct the value belongs to: the
// run's in TrainRunOptions, the env's in EnvOptions, the trainer's in TrainerOptions's
// defaults for the algorithm (a trainer parameter given is applied over them).
#include <CLI/CLI.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "controllers/learning/trainer.h"
#include "engine/json_fields.h"

namespace sparring::lab {

struct TrainRunOptions;

struct TrainParameter {
  enum class Scope { All, Ppo, PpoCma };  // PpoCma: both ppo-cma variants
  std::string name, help;
  std::string json;           // the config.json key
  Scope scope = Scope::All;
  bool sweepable = false;
  bool inJsonSinceV1 = true;  // false: runs made before it lack the key and get the default
  bool ofTrainer = false;     // a TrainerOptions setting: given values go to TrainRunOptions::trainer

  bool appliesTo(const std::string& algo) const;
  std::function<void(CLI::App&, TrainRunOptions&, const std::string& help)> addOption;
  std::function<void(TrainRunOptions&, const std::string&)> parse;  // throws std::invalid_argument naming --NAME
  // The value the run uses (the trainer's from its resolved config).
  std::function<nlohmann::json(const TrainRunOptions&, const TrainerOptions&)> toJson;
  // From config.json; `given` false (a version-1 file's 0 or "") leaves the default.
  std::function<void(TrainRunOptions&, const JsonField&)> fromJson;
  std::function<void(TrainerOptions&, const std::string&)> apply;  // trainer parameters: a checked value onto the config
};

const std::vector<TrainParameter>& trainParameters();
// Throws std::invalid_argument naming the known ones if there is no such parameter.
const TrainParameter& trainParameter(const std::string& name);
// "a, b, c": the parameters grid may sweep.
std::string sweepableParameterNames();

}  // namespace sparring::lab
