#include "engine/asset_error.h"

namespace sparring {

static std::string formatAssetError(const std::string& file, const std::string& field,
                                    const std::string& problem) {
  std::string text = file;
  if (!field.empty()) text += ": " + field;
  return text + ": " + problem;
}

AssetError::AssetError(std::string file, std::string field, std::string problem)
    : std::runtime_error(formatAssetError(file, field, problem)),
      file_(std::move(file)),
      field_(std::move(field)),
      problem_(std::move(problem)) {}

}  // namespace sparring
