#include "json_writer.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace svr::cil::detail {

namespace {

std::string Indent(int depth) { return std::string(static_cast<std::size_t>(2 * depth), ' '); }

std::string Printed(double value, int digits) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.*g", digits, value);
  return buffer;
}

}  // namespace

std::string JsonString(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escape[8];
      std::snprintf(escape, sizeof(escape), "\\u%04x", static_cast<unsigned>(c));
      out += escape;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string JsonNumber(double value) {
  if (!std::isfinite(value)) throw std::invalid_argument("JsonNumber: " + Printed(value, 17) + " is not finite");
  const std::string shorter = Printed(value, 15);
  return std::strtod(shorter.c_str(), nullptr) == value ? shorter : Printed(value, 17);
}

std::string JsonInteger(std::int64_t value) { return std::to_string(value); }

std::string JsonArray(const std::vector<std::string>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) out += (i == 0 ? "" : ", ") + values[i];
  return out + "]";
}

JsonObject& JsonObject::Add(const std::string& key, std::string json) {
  members_.push_back({key, std::move(json), nullptr});
  return *this;
}

JsonObject& JsonObject::Add(const std::string& key, const JsonObject& object) {
  members_.push_back({key, "", std::make_shared<const JsonObject>(object)});
  return *this;
}

std::string JsonObject::Dump(int depth) const {
  if (members_.empty()) return "{}";
  std::string out = "{\n";
  for (std::size_t i = 0; i < members_.size(); ++i) {
    const Member& member = members_[i];
    out += Indent(depth + 1) + JsonString(member.key) + ": " +
           (member.object ? member.object->Dump(depth + 1) : member.json);
    out += i + 1 < members_.size() ? ",\n" : "\n";
  }
  return out + Indent(depth) + "}";
}

}  // namespace svr::cil::detail
