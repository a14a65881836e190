#pragma once
// Typed, path-aware access to a JSON document. Every accessor either returns a
// valid value or throws AssetError naming the file, the field path (e.g.
// "joints[3].limits_deg[1]") and the problem. Objects are strict: a key the
// format does not know is reported, so a typo never silently becomes a default.
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "engine/asset_error.h"

namespace sparring {

class JsonField {
 public:
  JsonField(const nlohmann::json& node, std::string file, std::string path);

  // Parses text (reporting syntax errors with line and column) into a document
  // that owns the JSON; fields reference it, so keep it alive while reading.
  static nlohmann::json parseDocument(const std::string& text, const std::string& file);
  static std::string readFile(const std::string& path);

  const std::string& path() const { return path_; }
  const std::string& file() const { return file_; }
  const nlohmann::json& raw() const { return *node_; }

  [[noreturn]] void fail(const std::string& problem) const;

  // A document's "format" tag and "version" (this build reads version 1).
  void requireFormat(const char* format, int version = 1) const;  // "format" and "version" match

  // Object access.
  void requireObject() const;
  void allowOnlyKeys(std::initializer_list<const char*> keys) const;
  bool has(const char* key) const;
  JsonField operator[](const char* key) const;  // required
  std::optional<JsonField> optional(const char* key) const;

  // Array access.
  std::vector<JsonField> elements(size_t minCount = 0) const;

  // Scalars.
  double number() const;
  double positiveNumber() const;
  double nonNegativeNumber() const;
  int integer() const;
  bool boolean() const;
  std::string string() const;
  Eigen::Vector3d vec3() const;
  std::vector<double> numbers() const;

  // Shorthands for members with defaults.
  double number(const char* key, double fallback) const;
  double positiveNumber(const char* key, double fallback) const;
  int integer(const char* key, int fallback) const;
  bool boolean(const char* key, bool fallback) const;

 private:
  const char* typeName() const;
  const nlohmann::json* node_;
  std::string file_, path_;
};

}  // namespace sparring
