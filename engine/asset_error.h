#pragma once
// An error in a data file (character, scene, settings): names the file, the
// field's JSON path and what is wrong, so a user can fix it without a debugger.
#include <stdexcept>
#include <string>

namespace sparring {

class AssetError : public std::runtime_error {
 public:
  AssetError(std::string file, std::string field, std::string problem);

  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, field_, problem_;
};

}  // namespace sparring
