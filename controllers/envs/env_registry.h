#pragma once
// Every env of the lab by name, over the libraries that define them (learning,
// locomotion, llc): what the lab's commands, the client's policy viewer, the
// landscapes and the Python module build envs with.
#include <memory>
#include <string>
#include <vector>

#include "controllers/learning/env.h"

namespace sparring {

// A fresh environment by name; assetsDir holds the characters and scenes. Throws
// std::invalid_argument (or AssetError naming a file) on an unknown name or bad options.
std::unique_ptr<Env> makeEnv(const std::string& name, const std::string& assetsDir, const EnvOptions& options = {});
std::vector<std::string> envNames();

}  // namespace sparring
