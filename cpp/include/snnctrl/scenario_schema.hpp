// The one table of scenario fields (section.key, type, default, allowed values, shape,
// one-line doc) and the loader that turns a value tree (a TOML file as a Python dict,
// say) into a validated Scenario. docs/scenarios.md is generated from this table.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "snnctrl/config_value.hpp"
#include "snnctrl/scenario.hpp"

namespace snnctrl {

enum class FieldType { Float, Int, Bool, String, Enum, Vector, Matrix, Tables, Strings };

// The Scenario member a plain scalar row fills (Float, Int, Bool, Enum). The loader
// (scenario_build.cpp) and the text form (scenario_io.cpp) handle every row that has one
// from the table; rows without one (shape rules, cross-field logic) have their own code.
struct ScalarMember {
  std::function<double&(Scenario&)> real;                      // Float
  std::function<int&(Scenario&)> integer;                      // Int
  std::function<bool&(Scenario&)> flag;                        // Bool
  std::function<std::string(const Scenario&)> get_name;        // Enum: the value's name
  std::function<bool(Scenario&, const std::string&)> set_name;  // Enum: false on an unknown name
  explicit operator bool() const { return real || integer || flag || (get_name && set_name); }
};

struct FieldInfo {
  std::string section;   // "" for the top-level keys
  std::string key;
  FieldType type = FieldType::Float;
  bool required = false;
  ConfigValue default_value;          // null: none (see default_doc) or required
  std::vector<std::string> choices;   // Enum only
  std::string shape;                  // e.g. "nx x nx"; empty where free
  std::string default_doc;            // what a null default means, e.g. "x0"
  std::string doc;
  std::vector<FieldInfo> items;       // Tables only: the keys of one table of the list
  ScalarMember member;                // plain scalar rows only (else empty)

  std::string dotted() const { return section.empty() ? key : section + "." + key; }
};

// "float", "int", "bool", "string", "enum", "vector", "matrix", "list of tables", "list of strings".
const char* field_type_name(FieldType t);

// Every field, top-level keys first, then section by section.
const std::vector<FieldInfo>& scenario_fields();
// The section names in order (without the top level).
std::vector<std::string> scenario_sections();
// The field `section.key`, or nullptr.
const FieldInfo* find_field(const std::string& section, const std::string& key);

// The tree with every section and key, defaults filled in (given values unchanged).
// Throws InvalidArgument ("section.key: problem") on an unknown section or key, a
// missing required key or a section that is not a table.
ConfigValue complete_config(const ConfigValue& raw);

// The validated Scenario of a tree: types, choices, shapes, steps = round(t_final / dt),
// the reference trajectory, then Scenario::validate(). Throws InvalidArgument.
Scenario scenario_from_config(const ConfigValue& raw);

// A square matrix: a number times the identity (needs n), a flat list as the diagonal,
// or a list of rows; n < 0: any size. Entries must be finite.
Mat square_matrix(const ConfigValue& v, const std::string& key, long n = -1);
// The one rule for 1-D lists of B and C (and of D, Dbar): a number is 1 x 1, a flat list
// is one row; an input matrix read as one row of a model with nx != 1 states is the
// column (one input). Entries must be finite. Throws InvalidArgument naming `key`.
Mat row_matrix(const ConfigValue& v, const std::string& key);
Mat input_matrix(const ConfigValue& v, const std::string& key, long nx);
// A model from A (square_matrix), B (input_matrix) and C (row_matrix); errors name
// prefix + "A", "B" or "C".
LinearModel linear_model(const ConfigValue& A, const ConfigValue& B, const ConfigValue& C,
                         const std::string& prefix = "");

}  // namespace snnctrl
