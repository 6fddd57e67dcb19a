// A generic value tree (what a TOML file or a Python dict holds): null, bool, integer,
// double, string, list or table. The faces convert their own objects into it without
// applying any rule; the core's scenario schema (scenario_schema.hpp) gives it meaning.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace snnctrl {

class ConfigValue {
 public:
  enum class Kind { Null, Bool, Int, Double, String, List, Table };
  using List = std::vector<ConfigValue>;
  using Table = std::vector<std::pair<std::string, ConfigValue>>;  // keeps the given order

  ConfigValue() = default;  // null
  static ConfigValue boolean(bool v) { return ConfigValue(v); }
  static ConfigValue integer(std::int64_t v) { return ConfigValue(v); }
  static ConfigValue real(double v) { return ConfigValue(v); }
  static ConfigValue string(std::string v) { return ConfigValue(std::move(v)); }
  static ConfigValue list(List v = {}) { return ConfigValue(std::move(v)); }
  static ConfigValue table(Table v = {}) { return ConfigValue(std::move(v)); }

  Kind kind() const { return static_cast<Kind>(v_.index()); }
  bool is(Kind k) const { return kind() == k; }
  bool is_null() const { return is(Kind::Null); }
  bool is_number() const { return is(Kind::Int) || is(Kind::Double); }

  // Accessors assume the kind was checked (std::bad_variant_access otherwise).
  bool as_bool() const { return std::get<bool>(v_); }
  std::int64_t as_int() const { return std::get<std::int64_t>(v_); }
  double as_number() const;  // Int or Double as a double
  const std::string& as_string() const { return std::get<std::string>(v_); }
  const List& as_list() const { return std::get<List>(v_); }
  const Table& as_table() const { return std::get<Table>(v_); }
  List& as_list() { return std::get<List>(v_); }
  Table& as_table() { return std::get<Table>(v_); }

  // Tables: the entry of `key`, or nullptr.
  const ConfigValue* find(const std::string& key) const;
  // Tables: replaces or appends the entry of `key`.
  void set(const std::string& key, ConfigValue value);

 private:
  template <class T>
  explicit ConfigValue(T v) : v_(std::move(v)) {}
  std::variant<std::monostate, bool, std::int64_t, double, std::string, List, Table> v_;
};

// "null", "bool", "integer", "float", "string", "list", "table": for error messages.
const char* kind_name(ConfigValue::Kind k);

}  // namespace snnctrl
