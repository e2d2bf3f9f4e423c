#include "svr/base/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <string_view>
#include <system_error>
#include <utility>

namespace svr {

namespace config_detail {

// What ConfigNode::RecordReads() keeps; paths are normalised ("cameras[].rate_hz").
struct ReadRecord {
  std::vector<ParameterRead> reads;
  std::map<std::string, std::size_t> read_index;  // path -> position in reads
  std::set<std::string> found_by_lookup;  // a required Get after Has() found the key is optional
  std::vector<std::string> absent_lookups;
  std::set<std::string> absent_seen;
};

struct SharedState {
  std::string origin;
  // Keys read, by path of the mapping they belong to. A path is present from the moment
  // its mapping was opened (root, Child, OptionalChild, ChildList), even with no key read.
  std::map<std::string, std::set<std::string>> read_keys;
  std::unique_ptr<ReadRecord> record;  // null unless RecordReads(): one pointer test per read
};

}  // namespace config_detail

namespace {

// yaml-cpp's tag for a plain (unquoted, untagged) scalar; quoted scalars get "!".
constexpr std::string_view kPlainScalarTag = "?";
constexpr std::string_view kQuotedScalarTag = "!";
// Scalars longer than this are shortened in error messages.
constexpr std::size_t kMaxQuotedLength = 60;
// A key is suggested for an unknown one if at most one edit per this many characters
// separates them (at least one edit): "rat_hz" -> "rate_hz".
constexpr std::size_t kCharsPerAllowedEdit = 3;
// Deeper trees are rejected rather than risking unbounded recursion (alias cycles).
constexpr int kMaxNestingDepth = 64;
// Nodes of a document with its aliases expanded. yaml-cpp shares an aliased node instead of
// copying it, so a few lines of nested aliases (a "billion laughs") parse fast and then take
// forever to walk; the shipped worlds have a few thousand.
constexpr std::size_t kMaxExpandedNodes = 1'000'000;
// Largest configuration file read, bytes (the shipped ones are a few tens of KB).
constexpr std::uintmax_t kMaxFileBytes = 64ULL << 20;

// Operator-facing description of a value type: "a number" + "double".
struct TypeText {
  const char* noun;
  const char* detail;  // empty if the noun says it all
};

template <class T>
constexpr TypeText kTypeText{"", ""};
template <>
constexpr TypeText kTypeText<bool>{"a boolean", "true or false"};
template <>
constexpr TypeText kTypeText<int>{"an integer", "int"};
template <>
constexpr TypeText kTypeText<std::int64_t>{"an integer", "int64"};
template <>
constexpr TypeText kTypeText<std::uint32_t>{"a non-negative integer", "uint32"};
template <>
constexpr TypeText kTypeText<std::uint64_t>{"a non-negative integer", "uint64"};
template <>
constexpr TypeText kTypeText<double>{"a number", "double"};
template <>
constexpr TypeText kTypeText<float>{"a number", "float"};
template <>
constexpr TypeText kTypeText<std::string>{"a string", ""};
template <>
constexpr TypeText kTypeText<std::vector<double>>{"a list of numbers", "double"};
template <>
constexpr TypeText kTypeText<std::vector<int>>{"a list of integers", "int"};
template <>
constexpr TypeText kTypeText<std::vector<std::string>>{"a list of strings", ""};

template <class T>
std::string Expected() {
  const TypeText& text = kTypeText<T>;
  std::string out = text.noun;
  if (text.detail[0] != '\0') {
    out += " (";
    out += text.detail;
    out += ")";
  }
  return out;
}

template <class T>
struct IsVector : std::false_type {};
template <class E>
struct IsVector<std::vector<E>> : std::true_type {};

// 1-based line of a node, 0 if unknown.
int LineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() ? 0 : mark.line + 1;
}

std::string LineSuffix(int line) {
  return line > 0 ? " (line " + std::to_string(line) + ")" : std::string();
}

std::string JoinPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string IndexPath(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

std::string Shorten(const std::string& text) {
  if (text.size() <= kMaxQuotedLength) {
    return text;
  }
  return text.substr(0, kMaxQuotedLength) + "...";
}

bool IsPlainScalar(const YAML::Node& node) {
  return node.IsScalar() && node.Tag() == kPlainScalarTag;
}

// What a value is, for "got ..." in messages.
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "an empty value";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar:
      if (node.Tag() == kPlainScalarTag) {
        return "'" + Shorten(node.Scalar()) + "'";
      }
      if (node.Tag() == kQuotedScalarTag) {
        return "\"" + Shorten(node.Scalar()) + "\" (a quoted string)";
      }
      return "'" + Shorten(node.Scalar()) + "' (tagged " + node.Tag() + ")";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

// Where a value sits, for messages.
struct Where {
  const std::string& origin;
  std::string path;
  int line;
};

std::string KeyPrefix(const Where& where) {
  return where.origin + ": key '" + where.path + "'" + LineSuffix(where.line);
}

[[noreturn]] void ThrowExpected(const Where& where, const std::string& expected,
                                const std::string& got) {
  throw ConfigError(KeyPrefix(where) + ": expected " + expected + ", got " + got);
}

template <class T>
std::string FormatNumber(T value) {
  if constexpr (std::is_integral_v<T>) {
    return std::to_string(value);
  } else {
    if (std::isnan(value)) {
      return "nan";
    }
    if (std::isinf(value)) {
      return value > 0 ? "inf" : "-inf";
    }
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    return std::string(buffer, result.ptr);
  }
}

template <class T>
std::string RangeText(T lo, T hi) {
  return "[" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]";
}

// The type names of ParameterRead::type.
template <class T>
constexpr const char* kTypeName = "";
template <>
constexpr const char* kTypeName<bool> = "bool";
template <>
constexpr const char* kTypeName<int> = "int";
template <>
constexpr const char* kTypeName<std::int64_t> = "int64";
template <>
constexpr const char* kTypeName<std::uint32_t> = "uint32";
template <>
constexpr const char* kTypeName<std::uint64_t> = "uint64";
template <>
constexpr const char* kTypeName<double> = "double";
template <>
constexpr const char* kTypeName<float> = "float";
template <>
constexpr const char* kTypeName<std::string> = "string";
template <>
constexpr const char* kTypeName<std::vector<double>> = "list of double";
template <>
constexpr const char* kTypeName<std::vector<int>> = "list of int";
template <>
constexpr const char* kTypeName<std::vector<std::string>> = "list of string";

// A value as ParameterRead shows it.
template <class T>
std::string FormatValue(const T& value) {
  if constexpr (std::is_same_v<T, bool>) {
    return value ? "true" : "false";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return value.empty() ? "\"\"" : value;
  } else if constexpr (IsVector<T>::value) {
    std::string out = "[";
    for (std::size_t i = 0; i < value.size(); ++i) {
      out += (i == 0 ? "" : ", ") + FormatValue(value[i]);
    }
    return out + "]";
  } else {
    return FormatNumber(value);
  }
}

// "cameras[0].rate_hz" -> "cameras[].rate_hz": one parameter for every element of a list.
std::string NormalisedPath(const std::string& path) {
  std::string out;
  out.reserve(path.size());
  bool in_index = false;
  for (const char c : path) {
    if (in_index && std::isdigit(static_cast<unsigned char>(c))) {
      continue;
    }
    in_index = c == '[';
    out += c;
  }
  return out;
}

template <class T>
T ConvertInteger(const YAML::Node& node, const Where& where) {
  if (!IsPlainScalar(node)) {
    ThrowExpected(where, Expected<T>(), Describe(node));
  }
  const std::string& text = node.Scalar();
  std::string_view digits = text;
  const bool negative = !digits.empty() && digits.front() == '-';
  if (!digits.empty() && (digits.front() == '-' || digits.front() == '+')) {
    digits.remove_prefix(1);
  }
  int base = 10;  // YAML 1.2 core schema: decimal, 0x hex, 0o octal
  if (digits.size() > 2 && digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'o')) {
    base = digits[1] == 'x' ? 16 : 8;
    digits.remove_prefix(2);
  }
  if (digits.empty() || digits.front() == '-' || digits.front() == '+') {
    ThrowExpected(where, Expected<T>(), Describe(node));
  }
  unsigned long long magnitude = 0;
  const auto [end, error] =
      std::from_chars(digits.data(), digits.data() + digits.size(), magnitude, base);
  if (error == std::errc::invalid_argument || end != digits.data() + digits.size()) {
    ThrowExpected(where, Expected<T>(), Describe(node));
  }
  const bool overflow = error == std::errc::result_out_of_range;
  const std::string in_range =
      Expected<T>() + " in " +
      RangeText(std::numeric_limits<T>::min(), std::numeric_limits<T>::max());
  if constexpr (std::is_unsigned_v<T>) {
    if (negative && (overflow || magnitude != 0)) {
      ThrowExpected(where, Expected<T>(), Describe(node));
    }
    if (overflow || magnitude > std::numeric_limits<T>::max()) {
      ThrowExpected(where, in_range, Describe(node));
    }
    return static_cast<T>(magnitude);
  } else {
    const auto max_magnitude = static_cast<unsigned long long>(std::numeric_limits<T>::max());
    const unsigned long long limit = negative ? max_magnitude + 1 : max_magnitude;
    if (overflow || magnitude > limit) {
      ThrowExpected(where, in_range, Describe(node));
    }
    if (!negative) {
      return static_cast<T>(magnitude);
    }
    if (magnitude == max_magnitude + 1) {
      return std::numeric_limits<T>::min();
    }
    return static_cast<T>(-static_cast<T>(magnitude));
  }
}

template <class T>
T ConvertFloating(const YAML::Node& node, const Where& where) {
  if (!IsPlainScalar(node)) {
    ThrowExpected(where, Expected<T>(), Describe(node));
  }
  const std::string& text = node.Scalar();
  std::string_view body = text;
  bool negative = false;
  if (!body.empty() && (body.front() == '-' || body.front() == '+')) {
    negative = body.front() == '-';
    body.remove_prefix(1);
  }
  // YAML spellings of the special values.
  if (body == ".inf" || body == ".Inf" || body == ".INF") {
    return negative ? -std::numeric_limits<T>::infinity() : std::numeric_limits<T>::infinity();
  }
  if (text == ".nan" || text == ".NaN" || text == ".NAN") {
    return std::numeric_limits<T>::quiet_NaN();
  }
  // from_chars also takes "inf", "nan", "infinity"; YAML does not.
  if (body.empty() ||
      !(std::isdigit(static_cast<unsigned char>(body.front())) || body.front() == '.')) {
    ThrowExpected(where, Expected<T>(), Describe(node));
  }
  double magnitude = 0.0;
  const auto [end, error] = std::from_chars(body.data(), body.data() + body.size(), magnitude);
  if (error == std::errc::invalid_argument || end != body.data() + body.size()) {
    ThrowExpected(where, Expected<T>(), Describe(node));
  }
  if (error == std::errc::result_out_of_range ||
      (std::is_same_v<T, float> && magnitude > std::numeric_limits<float>::max())) {
    ThrowExpected(where, Expected<T>(), Describe(node) + " (out of range)");
  }
  return static_cast<T>(negative ? -magnitude : magnitude);
}

template <class T>
T ConvertScalar(const YAML::Node& node, const Where& where) {
  if constexpr (std::is_same_v<T, bool>) {
    if (IsPlainScalar(node) && (node.Scalar() == "true" || node.Scalar() == "false")) {
      return node.Scalar() == "true";
    }
    ThrowExpected(where, Expected<T>(), Describe(node));
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!node.IsScalar()) {
      ThrowExpected(where, Expected<T>(), Describe(node));
    }
    return node.Scalar();
  } else if constexpr (std::is_integral_v<T>) {
    return ConvertInteger<T>(node, where);
  } else {
    return ConvertFloating<T>(node, where);
  }
}

template <class T>
T Convert(const YAML::Node& node, const Where& where) {
  if constexpr (IsVector<T>::value) {
    using Element = typename T::value_type;
    if (!node.IsSequence()) {
      ThrowExpected(where, Expected<T>(), Describe(node));
    }
    T out;
    out.reserve(node.size());
    for (std::size_t i = 0; i < node.size(); ++i) {
      const YAML::Node element = node[i];
      out.push_back(ConvertScalar<Element>(
          element, Where{where.origin, IndexPath(where.path, i), LineOf(element)}));
    }
    return out;
  } else {
    return ConvertScalar<T>(node, where);
  }
}

struct Entry {
  YAML::Node key;
  YAML::Node value;
};

std::optional<Entry> FindEntry(const YAML::Node& map, const std::string& key) {
  for (auto it = map.begin(); it != map.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) {
      return Entry{it->first, it->second};
    }
  }
  return std::nullopt;
}

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) {
    row[j] = j;
  }
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// The known key closest to `unknown`, or empty if none is close enough to be a typo.
std::string ClosestKey(const std::string& unknown, const std::set<std::string>& known) {
  const std::size_t max_distance = std::max<std::size_t>(1, unknown.size() / kCharsPerAllowedEdit);
  std::string best;
  std::size_t best_distance = max_distance + 1;
  for (const std::string& candidate : known) {  // sorted: ties go to the first
    const std::size_t distance = EditDistance(unknown, candidate);
    if (distance < best_distance) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best;
}

void CheckStructure(const YAML::Node& node, const std::string& path, const std::string& origin,
                    int depth, std::size_t& visited) {
  if (depth > kMaxNestingDepth) {
    throw ConfigError(origin + ": key '" + path + "'" + LineSuffix(LineOf(node)) +
                      ": nested deeper than " + std::to_string(kMaxNestingDepth) + " levels");
  }
  if (++visited > kMaxExpandedNodes) {
    throw ConfigError(origin + ": more than " + std::to_string(kMaxExpandedNodes) +
                      " values with its aliases expanded (nested aliases?), at key '" + path + "'" +
                      LineSuffix(LineOf(node)));
  }
  if (node.IsMap()) {
    std::map<std::string, int> first_line;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string();
      const std::string child_path = JoinPath(path, key);
      const auto [previous, inserted] = first_line.emplace(key, LineOf(it->first));
      if (!inserted) {
        throw ConfigError(origin + ": duplicate key '" + child_path + "'" +
                          LineSuffix(LineOf(it->first)) + "; first defined on line " +
                          std::to_string(previous->second));
      }
      CheckStructure(it->second, child_path, origin, depth + 1, visited);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      CheckStructure(node[i], IndexPath(path, i), origin, depth + 1, visited);
    }
  }
}

}  // namespace

ConfigNode ConfigNode::FromString(const std::string& yaml, const std::string& origin_name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    std::string where;
    if (!e.mark.is_null()) {
      where = " at line " + std::to_string(e.mark.line + 1) + ", column " +
              std::to_string(e.mark.column + 1);
    }
    throw ConfigError(origin_name + ": YAML syntax error" + where + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin_name + ": cannot parse YAML: " + e.what());
  }
  if (root.IsNull()) {
    root = YAML::Node(YAML::NodeType::Map);
  } else if (!root.IsMap()) {
    throw ConfigError(origin_name + ": expected a mapping at the top level, got " + Describe(root));
  }
  std::size_t visited = 0;
  CheckStructure(root, "", origin_name, 0, visited);
  auto state = std::make_shared<config_detail::SharedState>();
  state->origin = origin_name;
  return ConfigNode(root, "", 0, std::move(state));
}

ConfigNode ConfigNode::LoadFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (status.type() == fs::file_type::not_found) {
    throw ConfigError(path + ": configuration file does not exist");
  }
  if (error) {
    throw ConfigError(path + ": cannot access configuration file: " + error.message());
  }
  if (!fs::is_regular_file(status)) {
    throw ConfigError(path + ": configuration path is not a regular file");
  }
  if (const std::uintmax_t bytes = fs::file_size(path, error); !error && bytes > kMaxFileBytes) {
    throw ConfigError(path + ": configuration file of " + std::to_string(bytes) + " bytes, more than the " +
                      std::to_string(kMaxFileBytes) + " read");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError(
        path + ": cannot open configuration file: " + std::generic_category().message(errno));
  }
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    throw ConfigError(path + ": cannot read configuration file");
  }
  return FromString(text, path);
}

ConfigNode::ConfigNode(const YAML::Node& node, std::string path, int line,
                       std::shared_ptr<config_detail::SharedState> state)
    : node_(std::make_shared<const YAML::Node>(node)),
      path_(std::move(path)),
      line_(line),
      state_(std::move(state)) {
  state_->read_keys.try_emplace(path_);
}

const std::string& ConfigNode::Origin() const { return state_->origin; }

std::string ConfigNode::KeyPath(const std::string& key) const { return JoinPath(path_, key); }

void ConfigNode::MarkRead(const std::string& key) const { state_->read_keys[path_].insert(key); }

void ConfigNode::RecordReads() {
  if (!state_->record) {
    state_->record = std::make_unique<config_detail::ReadRecord>();
  }
}

std::vector<ParameterRead> ConfigNode::Reads() const {
  return state_->record ? state_->record->reads : std::vector<ParameterRead>{};
}

std::vector<std::string> ConfigNode::AbsentLookups() const {
  return state_->record ? state_->record->absent_lookups : std::vector<std::string>{};
}

namespace {

// Adds one read to `record`; a key read again (another list element, a second lookup) keeps
// its first type, default and range and gains its value if that is new.
void RecordParameter(config_detail::ReadRecord& record, const std::string& path, const char* type,
                     bool has_default, std::optional<std::string> default_value,
                     std::optional<std::string> value) {
  const std::string key = NormalisedPath(path);
  auto [position, inserted] = record.read_index.try_emplace(key, record.reads.size());
  if (inserted) {
    ParameterRead read;
    read.key = key;
    read.type = type;
    read.required = !has_default && record.found_by_lookup.count(key) == 0;
    read.default_value = std::move(default_value);
    record.reads.push_back(std::move(read));
  }
  std::vector<std::string>& values = record.reads[position->second].values;
  if (value && std::find(values.begin(), values.end(), *value) == values.end()) {
    values.push_back(*std::move(value));
  }
}

void RecordLookup(config_detail::ReadRecord& record, const std::string& path, bool found) {
  const std::string key = NormalisedPath(path);
  if (found) {
    record.found_by_lookup.insert(key);
  } else if (record.absent_seen.insert(key).second) {
    record.absent_lookups.push_back(key);
  }
}

}  // namespace

template <class T>
T ConfigNode::GetImpl(const std::string& key, const T* default_value) const {
  MarkRead(key);
  const std::optional<Entry> entry = FindEntry(*node_, key);
  config_detail::ReadRecord* const record = state_->record.get();
  std::optional<std::string> default_text;
  if (record != nullptr && default_value != nullptr) {
    default_text = FormatValue(*default_value);
  }
  if (!entry) {
    if (default_value != nullptr) {
      if (record != nullptr) {
        RecordParameter(*record, KeyPath(key), kTypeName<T>, true, std::move(default_text),
                        std::nullopt);
      }
      return *default_value;
    }
    throw ConfigError(Origin() + ": missing required key '" + KeyPath(key) + "' (" +
                      kTypeText<T>.noun + ")");
  }
  T value = Convert<T>(entry->value, Where{Origin(), KeyPath(key), LineOf(entry->key)});
  if (record != nullptr) {
    RecordParameter(*record, KeyPath(key), kTypeName<T>, default_value != nullptr,
                    std::move(default_text), FormatValue(value));
  }
  return value;
}

template <class T>
T ConfigNode::GetInRangeImpl(const std::string& key, T lo, T hi, const T* default_value) const {
  const auto in_range = [lo, hi](T value) { return value >= lo && value <= hi; };
  if (!(lo <= hi)) {
    throw std::invalid_argument("ConfigNode::GetInRange: empty range " + RangeText(lo, hi) +
                                " for key '" + KeyPath(key) + "'");
  }
  if (default_value != nullptr && !in_range(*default_value)) {
    throw std::invalid_argument("ConfigNode::GetInRange: default " + FormatNumber(*default_value) +
                                " for key '" + KeyPath(key) + "' is outside " + RangeText(lo, hi));
  }
  const T value = GetImpl<T>(key, default_value);
  if (config_detail::ReadRecord* const record = state_->record.get()) {
    ParameterRead& read = record->reads[record->read_index.at(NormalisedPath(KeyPath(key)))];
    if (!read.range) {
      read.range = RangeText(lo, hi);
    }
  }
  if (!in_range(value)) {
    const std::optional<Entry> entry = FindEntry(*node_, key);
    const int line = entry ? LineOf(entry->key) : 0;
    throw ConfigError(KeyPrefix(Where{Origin(), KeyPath(key), line}) + ": expected a value in " +
                      RangeText(lo, hi) + ", got " + FormatNumber(value));
  }
  return value;
}

std::string ConfigNode::Get(const std::string& key, const char* default_value) const {
  const std::string default_string = default_value;
  return GetImpl<std::string>(key, &default_string);
}

bool ConfigNode::Has(const std::string& key) const {
  MarkRead(key);
  const bool found = FindEntry(*node_, key).has_value();
  if (state_->record) {
    RecordLookup(*state_->record, KeyPath(key), found);
  }
  return found;
}

ConfigNode ConfigNode::Child(const std::string& key) const {
  std::optional<ConfigNode> child = OptionalChild(key);
  if (!child) {
    throw ConfigError(Origin() + ": missing required key '" + KeyPath(key) + "' (a mapping)");
  }
  return *std::move(child);
}

std::optional<ConfigNode> ConfigNode::OptionalChild(const std::string& key) const {
  MarkRead(key);
  const std::optional<Entry> entry = FindEntry(*node_, key);
  if (state_->record) {
    RecordLookup(*state_->record, KeyPath(key), entry.has_value());
  }
  if (!entry) {
    return std::nullopt;
  }
  const int line = LineOf(entry->key);
  if (entry->value.IsNull()) {
    return ConfigNode(YAML::Node(YAML::NodeType::Map), KeyPath(key), line, state_);
  }
  if (!entry->value.IsMap()) {
    ThrowExpected(Where{Origin(), KeyPath(key), line}, "a mapping", Describe(entry->value));
  }
  return ConfigNode(entry->value, KeyPath(key), line, state_);
}

std::vector<ConfigNode> ConfigNode::ChildList(const std::string& key) const {
  MarkRead(key);
  const std::optional<Entry> entry = FindEntry(*node_, key);
  if (!entry) {
    throw ConfigError(Origin() + ": missing required key '" + KeyPath(key) +
                      "' (a list of mappings)");
  }
  std::vector<ConfigNode> children;
  if (entry->value.IsNull()) {
    return children;
  }
  if (!entry->value.IsSequence()) {
    ThrowExpected(Where{Origin(), KeyPath(key), LineOf(entry->key)}, "a list of mappings",
                  Describe(entry->value));
  }
  for (std::size_t i = 0; i < entry->value.size(); ++i) {
    const YAML::Node element = entry->value[i];
    const std::string element_path = IndexPath(KeyPath(key), i);
    if (!element.IsMap()) {
      ThrowExpected(Where{Origin(), element_path, LineOf(element)}, "a mapping", Describe(element));
    }
    children.push_back(ConfigNode(element, element_path, LineOf(element), state_));
  }
  return children;
}

std::vector<std::string> ConfigNode::Keys() const {
  std::vector<std::string> keys;
  for (auto it = node_->begin(); it != node_->end(); ++it) {
    keys.push_back(it->first.IsScalar() ? it->first.Scalar() : std::string());
  }
  return keys;
}

void ConfigNode::RejectUnknownKeys() const {
  const std::set<std::string>& known = state_->read_keys[path_];
  for (auto it = node_->begin(); it != node_->end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string();
    if (known.count(key) != 0) {
      continue;
    }
    std::string message = Origin() + ": unknown key '" + KeyPath(key) + "'" +
                          LineSuffix(LineOf(it->first)) + "; known keys here: ";
    if (known.empty()) {
      message += "(none)";
    }
    for (auto k = known.begin(); k != known.end(); ++k) {
      message += (k == known.begin() ? "" : ", ") + *k;
    }
    const std::string suggestion = ClosestKey(key, known);
    if (!suggestion.empty()) {
      message += "; did you mean '" + suggestion + "'?";
    }
    throw ConfigError(message);
  }
  // Recurse into the mappings that were opened as children.
  const auto opened = [this](const std::string& path) {
    return state_->read_keys.count(path) != 0;
  };
  for (auto it = node_->begin(); it != node_->end(); ++it) {
    const std::string child_path = KeyPath(it->first.Scalar());
    const YAML::Node value = it->second;
    if (value.IsMap() && opened(child_path)) {
      ConfigNode(value, child_path, LineOf(it->first), state_).RejectUnknownKeys();
    } else if (value.IsSequence()) {
      for (std::size_t i = 0; i < value.size(); ++i) {
        const YAML::Node element = value[i];
        const std::string element_path = IndexPath(child_path, i);
        if (element.IsMap() && opened(element_path)) {
          ConfigNode(element, element_path, LineOf(element), state_).RejectUnknownKeys();
        }
      }
    }
  }
}

ConfigError ConfigNode::Error(const std::string& key, const std::string& message) const {
  if (key.empty()) {
    if (path_.empty()) {
      return ConfigError(Origin() + ": " + message);
    }
    return ConfigError(KeyPrefix(Where{Origin(), path_, line_}) + ": " + message);
  }
  const std::optional<Entry> entry = FindEntry(*node_, key);
  const int line = entry ? LineOf(entry->key) : 0;
  return ConfigError(KeyPrefix(Where{Origin(), KeyPath(key), line}) + ": " + message);
}

// The supported types (config_detail::kIsValueType / kIsRangeType).
template bool ConfigNode::GetImpl<bool>(const std::string&, const bool*) const;
template int ConfigNode::GetImpl<int>(const std::string&, const int*) const;
template std::int64_t ConfigNode::GetImpl<std::int64_t>(const std::string&,
                                                        const std::int64_t*) const;
template std::uint32_t ConfigNode::GetImpl<std::uint32_t>(const std::string&,
                                                          const std::uint32_t*) const;
template std::uint64_t ConfigNode::GetImpl<std::uint64_t>(const std::string&,
                                                          const std::uint64_t*) const;
template double ConfigNode::GetImpl<double>(const std::string&, const double*) const;
template float ConfigNode::GetImpl<float>(const std::string&, const float*) const;
template std::string ConfigNode::GetImpl<std::string>(const std::string&, const std::string*) const;
template std::vector<double> ConfigNode::GetImpl<std::vector<double>>(
    const std::string&, const std::vector<double>*) const;
template std::vector<std::string> ConfigNode::GetImpl<std::vector<std::string>>(
    const std::string&, const std::vector<std::string>*) const;
template std::vector<int> ConfigNode::GetImpl<std::vector<int>>(const std::string&,
                                                                const std::vector<int>*) const;

template int ConfigNode::GetInRangeImpl<int>(const std::string&, int, int, const int*) const;
template std::int64_t ConfigNode::GetInRangeImpl<std::int64_t>(const std::string&, std::int64_t,
                                                               std::int64_t,
                                                               const std::int64_t*) const;
template std::uint32_t ConfigNode::GetInRangeImpl<std::uint32_t>(const std::string&, std::uint32_t,
                                                                 std::uint32_t,
                                                                 const std::uint32_t*) const;
template std::uint64_t ConfigNode::GetInRangeImpl<std::uint64_t>(const std::string&, std::uint64_t,
                                                                 std::uint64_t,
                                                                 const std::uint64_t*) const;
template double ConfigNode::GetInRangeImpl<double>(const std::string&, double, double,
                                                   const double*) const;
template float ConfigNode::GetInRangeImpl<float>(const std::string&, float, float,
                                                 const float*) const;

}  // namespace svr
