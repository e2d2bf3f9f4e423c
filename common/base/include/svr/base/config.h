#pragma once

// Strict YAML configuration reading. Every error names the file, the dotted key path
// and what was expected, so an operator can fix the file without reading code.
//
// Typical use in a service:
//
//   ImuConfig ImuConfig::FromConfig(const svr::ConfigNode& node) {
//     ImuConfig c;  // in-class defaults
//     c.rate_hz = node.GetInRange("rate_hz", 1.0, 1000.0, c.rate_hz);
//     c.frame_id = node.Get<std::string>("frame_id");
//     c.noise_density = node.Get("noise_density", c.noise_density);
//     return c;
//   }
//
//   auto root = svr::ConfigNode::LoadFile(options.config_path);
//   auto imu = ImuConfig::FromConfig(root.Child("imu"));
//   root.RejectUnknownKeys();  // after everything was read: catches typos anywhere
//
// For generated documentation, root.RecordReads() before the reader and root.Reads() after
// it list every parameter the reader read (svr/base/parameter_docs.h renders them).

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace YAML {
class Node;
}  // namespace YAML

namespace svr {

/// Any configuration problem: unreadable file, YAML syntax, missing key, wrong type,
/// out-of-range or unknown key. `Validate()` methods throw it for inconsistent values
/// too. what() is a complete, operator-facing sentence.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace config_detail {

// Types ConfigNode::Get supports.
template <class T>
inline constexpr bool kIsValueType = std::disjunction_v<
    std::is_same<T, bool>, std::is_same<T, int>, std::is_same<T, std::int64_t>,
    std::is_same<T, std::uint32_t>, std::is_same<T, std::uint64_t>, std::is_same<T, double>,
    std::is_same<T, float>, std::is_same<T, std::string>, std::is_same<T, std::vector<double>>,
    std::is_same<T, std::vector<std::string>>, std::is_same<T, std::vector<int>>>;

// Types ConfigNode::GetInRange supports: the numeric scalars.
template <class T>
inline constexpr bool kIsRangeType =
    kIsValueType<T> && std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;

// Keeps a parameter out of template argument deduction.
template <class T>
struct NonDeduced {
  using type = T;
};

struct SharedState;

}  // namespace config_detail

/// One parameter a configuration reader read, as recorded after ConfigNode::RecordReads().
struct ParameterRead {
  /// Dotted key path with list indices as "[]": "cameras[].rate_hz" for "cameras[0].rate_hz".
  std::string key;
  /// The type the code asked for: bool, int, int64, uint32, uint64, double, float, string,
  /// list of double, list of int, list of string.
  std::string type;
  /// Read without a default, and not after Has() had found the key: the file must have it.
  bool required = false;
  /// The default the code passes, formatted like `values`; none for a read without default.
  std::optional<std::string> default_value;
  /// "[lo, hi]" of GetInRange; none for Get.
  std::optional<std::string> range;
  /// The distinct values the file gives, in read order (several for a key under a list of
  /// mappings); empty if the file lacks the key. Numbers as the shortest text that reads back
  /// the same, strings as they are ("" for an empty one), lists as [a, b].
  std::vector<std::string> values;
};

/// A mapping in a YAML configuration, with the file it came from and its dotted key path
/// ("" for the root, "imu", "cameras[1]"). Copies and children share one record of the
/// keys read, so RejectUnknownKeys() on the root checks the whole tree.
///
/// Keys are single path components: Get("rate_hz") on Child("imu"), not Get("imu.rate_hz").
/// Values are strict: numbers and booleans must be plain (unquoted) YAML scalars, integers
/// must be written as integers, booleans only as true/false, an empty value (`key:` or `~`)
/// is not a value of any type. Duplicate keys are rejected when the file is loaded.
///
/// Not thread-safe: read configuration from one thread, at startup.
class ConfigNode {
 public:
  /// Reads and parses the YAML file at `path`; an empty file is an empty mapping.
  /// @throws ConfigError if the file does not exist, is not a regular file, cannot be
  ///   read, has a YAML syntax error (message has line and column), has a duplicate key,
  ///   or its top level is not a mapping. Messages start with `path`.
  static ConfigNode LoadFile(const std::string& path);

  /// Parses `yaml` as if it were the contents of a file called `origin_name`, which is
  /// used in every error message. Same errors as LoadFile().
  static ConfigNode FromString(const std::string& yaml, const std::string& origin_name);

  /// The value of required key `key`, converted to T (see kIsValueType for the list).
  /// @throws ConfigError if the key is missing or its value is not a T.
  template <class T>
  [[nodiscard]] T Get(const std::string& key) const {
    static_assert(config_detail::kIsValueType<T>,
                  "ConfigNode::Get: unsupported type; see config_detail::kIsValueType");
    return GetImpl<T>(key, nullptr);
  }

  /// The value of optional key `key`, or `default_value` if the key is absent.
  /// @throws ConfigError if the key is present but its value is not a T.
  template <class T>
  [[nodiscard]] T Get(const std::string& key, const T& default_value) const {
    static_assert(config_detail::kIsValueType<T>,
                  "ConfigNode::Get: unsupported type; see config_detail::kIsValueType");
    return GetImpl<T>(key, &default_value);
  }

  /// Get<std::string>(key, default) for a string literal default.
  [[nodiscard]] std::string Get(const std::string& key, const char* default_value) const;

  /// The value of required numeric key `key`, which must lie in [lo, hi] (inclusive; NaN
  /// never does). T must be given: GetInRange<int>("threads", 1, 64).
  /// @throws ConfigError if the key is missing, not a T or outside [lo, hi].
  /// @throws std::invalid_argument if lo > hi.
  template <class T>
  [[nodiscard]] T GetInRange(const std::string& key, typename config_detail::NonDeduced<T>::type lo,
                             typename config_detail::NonDeduced<T>::type hi) const {
    static_assert(config_detail::kIsRangeType<T>, "ConfigNode::GetInRange: T must be numeric");
    return GetInRangeImpl<T>(key, lo, hi, nullptr);
  }

  /// As above for an optional key: absent gives `default_value` (T is deduced from it).
  /// @throws ConfigError if the key is present but not a T or outside [lo, hi].
  /// @throws std::invalid_argument if lo > hi or `default_value` is outside [lo, hi].
  template <class T>
  [[nodiscard]] T GetInRange(const std::string& key, typename config_detail::NonDeduced<T>::type lo,
                             typename config_detail::NonDeduced<T>::type hi,
                             const T& default_value) const {
    static_assert(config_detail::kIsRangeType<T>, "ConfigNode::GetInRange: T must be numeric");
    return GetInRangeImpl<T>(key, lo, hi, &default_value);
  }

  /// True if this mapping has `key` (whatever its value). Counts as reading the key.
  [[nodiscard]] bool Has(const std::string& key) const;

  /// The mapping under required key `key`. An empty value (`imu:` with nothing below)
  /// is an empty mapping.
  /// @throws ConfigError if the key is missing or its value is not a mapping.
  [[nodiscard]] ConfigNode Child(const std::string& key) const;

  /// The mapping under `key`, or nullopt if the key is absent.
  /// @throws ConfigError if the key is present but its value is not a mapping.
  [[nodiscard]] std::optional<ConfigNode> OptionalChild(const std::string& key) const;

  /// The mappings in the list under required key `key`, with paths "key[0]", "key[1]"...
  /// @throws ConfigError if the key is missing, not a list, or an element is not a mapping.
  [[nodiscard]] std::vector<ConfigNode> ChildList(const std::string& key) const;

  /// The keys present in this mapping, in file order. Does not count as reading them.
  std::vector<std::string> Keys() const;

  /// Checks that every key in this mapping was read (Get, GetInRange, Has, Child...) and
  /// recurses into the children that were opened with Child/OptionalChild/ChildList.
  /// Call it after the whole tree was read. A mapping read as a whole value is not
  /// entered; a mapping only tested with Has() is not entered either.
  /// @throws ConfigError naming the first unknown key with its line, the keys read at
  ///   that level, and the closest one if it looks like a typo.
  void RejectUnknownKeys() const;

  /// An error about `key` of this mapping (or this mapping itself if `key` is empty),
  /// formatted like the others: "<file>: key '<path>' (line N): <message>". For checks
  /// that involve several values: `throw node.Error("max_range", "must exceed min_range");`
  ConfigError Error(const std::string& key, const std::string& message) const;

  /// The dotted path of `key` under this mapping, e.g. "imu.rate_hz".
  std::string KeyPath(const std::string& key) const;

  /// The dotted path of this mapping; empty for the root.
  const std::string& Path() const { return path_; }

  /// The file name (or origin name) given to LoadFile/FromString.
  const std::string& Origin() const;

  /// Starts recording the parameters read through this node, its copies and its children
  /// (they share one record), for generated documentation. Reads made before the call are not
  /// recorded. Recording changes nothing that is read, returned or thrown.
  void RecordReads();

  /// The parameters read since RecordReads() (empty without it), one per normalised key, in
  /// first-read order. Child/OptionalChild/ChildList are not parameters themselves (the keys
  /// read under them are), and neither is a key only tested with Has().
  std::vector<ParameterRead> Reads() const;

  /// The keys (normalised, in first-lookup order) that Has() or OptionalChild() looked for
  /// since RecordReads() and did not find: optional keys and sections this file leaves out,
  /// whose parameters the reader therefore did not reach.
  std::vector<std::string> AbsentLookups() const;

 private:
  ConfigNode(const YAML::Node& node, std::string path, int line,
             std::shared_ptr<config_detail::SharedState> state);

  // Defined and explicitly instantiated in config.cpp for the supported types.
  template <class T>
  T GetImpl(const std::string& key, const T* default_value) const;
  template <class T>
  T GetInRangeImpl(const std::string& key, T lo, T hi, const T* default_value) const;

  void MarkRead(const std::string& key) const;

  std::shared_ptr<const YAML::Node> node_;  // always a mapping
  std::string path_;
  int line_;  // 1-based line of the key that holds this mapping; 0 for the root
  std::shared_ptr<config_detail::SharedState> state_;
};

}  // namespace svr
