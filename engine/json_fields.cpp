#include "engine/json_fields.h"

#include <cmath>
#include <fstream>
#include <sstream>

namespace sparring {

JsonField::JsonField(const nlohmann::json& node, std::string file, std::string path)
    : node_(&node), file_(std::move(file)), path_(std::move(path)) {}

nlohmann::json JsonField::parseDocument(const std::string& text, const std::string& file) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // nlohmann's message carries line and column; drop its "[json.exception...]" prefix.
    std::string what = e.what();
    auto pos = what.find("] ");
    throw AssetError(file, "", "not valid JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)));
  }
}

std::string JsonField::readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw AssetError(path, "", "cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw AssetError(path, "", "read error");
  return text.str();
}

void JsonField::fail(const std::string& problem) const {
  throw AssetError(file_, path_.empty() ? "(top level)" : path_, problem);
}

const char* JsonField::typeName() const { return node_->type_name(); }

void JsonField::requireObject() const {
  if (!node_->is_object()) fail(std::string("expected an object, found ") + typeName());
}

void JsonField::allowOnlyKeys(std::initializer_list<const char*> keys) const {
  requireObject();
  for (const auto& item : node_->items()) {
    bool known = false;
    for (const char* k : keys) known = known || item.key() == k;
    if (!known) {
      std::string list;
      for (const char* k : keys) list += (list.empty() ? "" : ", ") + std::string(k);
      JsonField(item.value(), file_, path_.empty() ? item.key() : path_ + "." + item.key())
          .fail("unknown field (known fields here: " + list + ")");
    }
  }
}

void JsonField::requireFormat(const char* format, int version) const {
  requireObject();
  if ((*this)["format"].string() != format) (*this)["format"].fail(std::string("expected \"") + format + "\"");
  if ((*this)["version"].integer() != version)
    (*this)["version"].fail("unsupported version (this build reads version " + std::to_string(version) + ")");
}

bool JsonField::has(const char* key) const { return node_->is_object() && node_->contains(key); }

JsonField JsonField::operator[](const char* key) const {
  requireObject();
  auto it = node_->find(key);
  std::string childPath = path_.empty() ? key : path_ + "." + key;
  if (it == node_->end()) throw AssetError(file_, childPath, "missing required field");
  return JsonField(*it, file_, childPath);
}

std::optional<JsonField> JsonField::optional(const char* key) const {
  requireObject();
  auto it = node_->find(key);
  if (it == node_->end()) return std::nullopt;
  return JsonField(*it, file_, path_.empty() ? key : path_ + "." + key);
}

std::vector<JsonField> JsonField::elements(size_t minCount) const {
  if (!node_->is_array()) fail(std::string("expected an array, found ") + typeName());
  if (node_->size() < minCount)
    fail("expected at least " + std::to_string(minCount) + " entries, found " + std::to_string(node_->size()));
  std::vector<JsonField> out;
  out.reserve(node_->size());
  for (size_t i = 0; i < node_->size(); ++i)
    out.emplace_back((*node_)[i], file_, path_ + "[" + std::to_string(i) + "]");
  return out;
}

double JsonField::number() const {
  if (!node_->is_number()) fail(std::string("expected a number, found ") + typeName());
  double v = node_->get<double>();
  if (!std::isfinite(v)) fail("expected a finite number");
  return v;
}

double JsonField::positiveNumber() const {
  double v = number();
  if (!(v > 0)) fail("must be positive, found " + node_->dump());
  return v;
}

double JsonField::nonNegativeNumber() const {
  double v = number();
  if (v < 0) fail("must not be negative, found " + node_->dump());
  return v;
}

int JsonField::integer() const {
  if (!node_->is_number_integer()) fail(std::string("expected an integer, found ") + node_->dump());
  auto v = node_->get<long long>();
  if (v < -1000000000LL || v > 1000000000LL) fail("integer out of range");
  return static_cast<int>(v);
}

bool JsonField::boolean() const {
  if (!node_->is_boolean()) fail(std::string("expected true or false, found ") + typeName());
  return node_->get<bool>();
}

std::string JsonField::string() const {
  if (!node_->is_string()) fail(std::string("expected a string, found ") + typeName());
  return node_->get<std::string>();
}

Eigen::Vector3d JsonField::vec3() const {
  if (!node_->is_array() || node_->size() != 3) fail("expected an array of 3 numbers, found " + node_->dump());
  auto e = elements();
  return {e[0].number(), e[1].number(), e[2].number()};
}

std::vector<double> JsonField::numbers() const {
  std::vector<double> out;
  for (const auto& e : elements()) out.push_back(e.number());
  return out;
}

double JsonField::number(const char* key, double fallback) const {
  auto f = optional(key);
  return f ? f->number() : fallback;
}

double JsonField::positiveNumber(const char* key, double fallback) const {
  auto f = optional(key);
  return f ? f->positiveNumber() : fallback;
}

int JsonField::integer(const char* key, int fallback) const {
  auto f = optional(key);
  return f ? f->integer() : fallback;
}

bool JsonField::boolean(const char* key, bool fallback) const {
  auto f = optional(key);
  return f ? f->boolean() : fallback;
}

}  // namespace sparring
