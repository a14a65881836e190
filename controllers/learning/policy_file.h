#pragma once
// Versioned files for trained networks:
//   policy file ("sparring-policy" v1): the env it was trained on, the policy's
//     architecture and parameters and the observation normalizer; what rollouts load.
//   checkpoint ("sparring-checkpoint" v1): a policy file plus the value network, the
//     Adam moments, the return normalizer and the counters; what `train` resumes from.
// JSON (parameters print exactly: a round trip is bit-identical). Reading checks the
// format, the version and every shape, and names the file and field on error.
// Writing goes through a temporary file and a rename, so a crash leaves the old file.
#include <string>

#include "controllers/learning/env.h"
#include "controllers/learning/gaussian_policy.h"
#include "controllers/learning/running_norm.h"
#include "controllers/learning/trainer.h"

namespace sparring {

struct PolicyFile {
  std::string env;
  EnvOptions envOptions;  // what the env was built with (character, reference): rollouts rebuild it
  GaussianPolicy policy;
  bool normalized = false;
  RunningNormalizer normalizer;
};

void savePolicy(const std::string& path, const std::string& env, const GaussianPolicy& policy,
                const RunningNormalizer* normalizer, const EnvOptions& envOptions = {});
PolicyFile loadPolicy(const std::string& path);

void saveCheckpoint(const std::string& path, const std::string& env, Trainer& trainer);
// Into a trainer built with the checkpoint's configuration; throws AssetError if the
// file does not match it.
void loadCheckpoint(const std::string& path, const std::string& env, Trainer& trainer);

// Write text to path atomically (temporary file + rename).
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace sparring
