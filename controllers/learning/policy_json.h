#pragma once
// A policy as a JSON object inside another document (an LLC file holds its network so),
// and the pieces of it other files hold too: vectors printed exactly, Adam's state.
#include <nlohmann/json.hpp>

#include "controllers/learning/policy_file.h"
#include "engine/json_fields.h"

namespace sparring {

nlohmann::json policyToJson(const std::string& env, const GaussianPolicy& policy, const RunningNormalizer* normalizer,
                            const EnvOptions& envOptions = {});
PolicyFile policyFromJson(const JsonField& field);  // a "sparring-policy" object; AssetError naming the field

nlohmann::json vectorJson(const Eigen::VectorXd& v);
Eigen::VectorXd readVector(const JsonField& field, long size);  // size < 0: any; AssetError on another size
class Adam;
nlohmann::json adamJson(Adam& adam);
void readAdam(const JsonField& field, Adam& adam);  // into an Adam of the right size; AssetError on another

}  // namespace sparring
