#pragma once
// A policy as a JSON object inside another document (an LLC file holds its network so).
#include <nlohmann/json.hpp>

#include "controllers/learning/policy_file.h"
#include "engine/json_fields.h"

namespace sparring {

nlohmann::json policyToJson(const std::string& env, const GaussianPolicy& policy, const RunningNormalizer* normalizer,
                            const EnvOptions& envOptions = {});
PolicyFile policyFromJson(const JsonField& field);  // a "sparring-policy" object; AssetError naming the field

}  // namespace sparring
