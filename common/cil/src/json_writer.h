#pragma once

// A minimal JSON writer for the model's side file and the .npy index: objects of numbers,
// strings, arrays and nested objects, written indented. Reading goes through svr::ConfigNode
// (YAML parses JSON), which is strict and names file, key and line in its errors.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace svr::cil::detail {

/// @p text as a JSON string literal (quotes, backslashes and control characters escaped).
std::string JsonString(const std::string& text);
/// The shortest of %.15g / %.17g that reads back as @p value. @throws std::invalid_argument
/// for NaN or infinity, which JSON cannot hold.
std::string JsonNumber(double value);
std::string JsonInteger(std::int64_t value);
/// [a, b, ...] of already-written JSON values, on one line.
std::string JsonArray(const std::vector<std::string>& values);

/// An object whose members keep the order they were added in.
class JsonObject {
 public:
  /// Adds @p key with @p json, an already-written JSON value (JsonString, JsonNumber, ...).
  JsonObject& Add(const std::string& key, std::string json);
  /// Adds @p key with a nested object.
  JsonObject& Add(const std::string& key, const JsonObject& object);
  /// The object, two spaces of indent per level, starting at @p depth; no trailing newline.
  std::string Dump(int depth = 0) const;

 private:
  struct Member {
    std::string key;
    std::string json;                     ///< when object is null
    std::shared_ptr<const JsonObject> object;
  };
  std::vector<Member> members_;
};

}  // namespace svr::cil::detail
