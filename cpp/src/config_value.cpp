#include "snnctrl/config_value.hpp"

namespace snnctrl {

double ConfigValue::as_number() const {
  return is(Kind::Int) ? static_cast<double>(as_int()) : std::get<double>(v_);
}

const ConfigValue* ConfigValue::find(const std::string& key) const {
  for (const auto& kv : as_table())
    if (kv.first == key) return &kv.second;
  return nullptr;
}

void ConfigValue::set(const std::string& key, ConfigValue value) {
  for (auto& kv : as_table())
    if (kv.first == key) {
      kv.second = std::move(value);
      return;
    }
  as_table().emplace_back(key, std::move(value));
}

const char* kind_name(ConfigValue::Kind k) {
  switch (k) {
    case ConfigValue::Kind::Null: return "null";
    case ConfigValue::Kind::Bool: return "bool";
    case ConfigValue::Kind::Int: return "integer";
    case ConfigValue::Kind::Double: return "float";
    case ConfigValue::Kind::String: return "string";
    case ConfigValue::Kind::List: return "list";
    case ConfigValue::Kind::Table: return "table";
  }
  return "?";
}

}  // namespace snnctrl
