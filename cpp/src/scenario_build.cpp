// scenario_from_config: the rules that turn a value tree into a Scenario (types, matrix
// shorthands, steps, reference trajectory). The field table is in scenario_schema.cpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "snnctrl/loop_rules.hpp"
#include "snnctrl/network_scale.hpp"
#include "snnctrl/presets.hpp"
#include "snnctrl/scenario_enums.hpp"
#include "snnctrl/scenario_schema.hpp"
#include "snnctrl/suggest.hpp"

namespace snnctrl {

namespace {

using Kind = ConfigValue::Kind;

std::string describe(const ConfigValue& v) {
  std::ostringstream os;
  switch (v.kind()) {
    case Kind::Bool: os << "bool " << (v.as_bool() ? "true" : "false"); break;
    case Kind::String: os << "string '" << v.as_string() << "'"; break;
    case Kind::Int: os << "integer " << v.as_int(); break;
    case Kind::Double: os << "float " << v.as_number(); break;
    default: os << "a " << kind_name(v.kind());
  }
  return os.str();
}

// A bool is not a number and a string is not a number: only Int and Double pass.
double number(const ConfigValue& v, const std::string& key) {
  if (!v.is_number()) throw InvalidArgument(key, "expected a number, got " + describe(v));
  return v.as_number();
}

// An integer in [lo, hi]; an integral float is accepted, nothing is truncated.
long integer(const ConfigValue& v, const std::string& key, double lo, double hi) {
  if (v.is(Kind::Int)) {
    if (v.as_int() < lo || v.as_int() > hi)
      throw InvalidArgument(key, "integer " + std::to_string(v.as_int()) + " out of range");
    return static_cast<long>(v.as_int());
  }
  if (!v.is(Kind::Double) || !std::isfinite(v.as_number()) || std::floor(v.as_number()) != v.as_number())
    throw InvalidArgument(key, "expected an integer, got " + describe(v));
  if (v.as_number() < lo || v.as_number() > hi) throw InvalidArgument(key, describe(v) + " out of range");
  return static_cast<long>(v.as_number());
}

int int32(const ConfigValue& v, const std::string& key) {
  return static_cast<int>(integer(v, key, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
}

bool flag(const ConfigValue& v, const std::string& key) {
  if (!v.is(Kind::Bool)) throw InvalidArgument(key, "expected true or false, got " + describe(v));
  return v.as_bool();
}

std::string text(const ConfigValue& v, const std::string& key) {
  if (!v.is(Kind::String)) throw InvalidArgument(key, "expected a string, got " + describe(v));
  return v.as_string();
}

// Names go into the FMU's modelDescription.xml and messages: no control characters.
const std::string& printable(const std::string& v, const std::string& key) {
  for (unsigned char ch : v)
    if (ch < 0x20 || ch == 0x7f) throw InvalidArgument(key, "contains a control character (e.g. a newline)");
  return v;
}

std::string shape_text(long r, long c) { return "(" + std::to_string(r) + ", " + std::to_string(c) + ")"; }

// A number (ndim 0), a list of numbers (1) or a list of equally long lists (2), as
// numpy.asarray would read it; a 1-D array is returned as one row.
struct Array {
  int ndim;
  Mat m;
};

Array array(const ConfigValue& v, const std::string& key) {
  if (v.is_number()) return {0, Mat::Constant(1, 1, v.as_number())};
  if (!v.is(Kind::List)) throw InvalidArgument(key, "expected numbers, got " + describe(v));
  const auto& rows = v.as_list();
  const bool nested = !rows.empty() && rows[0].is(Kind::List);
  if (!nested) {
    Mat m(1, rows.size());
    for (size_t j = 0; j < rows.size(); ++j) m(0, j) = number(rows[j], key);
    return {1, m};
  }
  const size_t cols = rows[0].as_list().size();
  Mat m(rows.size(), cols);
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i].is(Kind::List) || rows[i].as_list().size() != cols)
      throw InvalidArgument(key, "rows of a matrix must be lists of equal length");
    for (size_t j = 0; j < cols; ++j) {
      if (rows[i].as_list()[j].is(Kind::List)) throw InvalidArgument(key, "expected at most 2 dimensions");
      m(i, j) = number(rows[i].as_list()[j], key);
    }
  }
  return {2, m};
}

void finite(const Mat& m, const std::string& key) {
  if (!m.allFinite()) throw InvalidArgument(key, "contains NaN or Inf");
}

void shape(const Mat& m, long rows, long cols, const std::string& key) {
  if (m.rows() != rows || m.cols() != cols)
    throw InvalidArgument(key, "expected shape " + shape_text(rows, cols) + ", got " + shape_text(m.rows(), m.cols()));
}

}  // namespace

LinearModel linear_model(const ConfigValue& a, const ConfigValue& b, const ConfigValue& c, const std::string& prefix) {
  const Mat A = square_matrix(a, prefix + "A");
  const Mat B = input_matrix(b, prefix + "B", A.rows()), C = row_matrix(c, prefix + "C");
  try {
    return LinearModel(A, B, C);
  } catch (const InvalidArgument& e) {  // the model names its matrices "A", "B", "C"
    throw InvalidArgument(prefix + e.parameter(), std::string(e.what()).substr(e.parameter().size() + 2));
  }
}

Mat square_matrix(const ConfigValue& v, const std::string& key, long n) {
  Array a = array(v, key);
  if (a.ndim == 0 && n < 0) throw InvalidArgument(key, "a scalar needs a known shape");
  Mat m = a.ndim == 0 ? Mat(a.m(0, 0) * Mat::Identity(n, n)) : a.ndim == 1 ? Mat(a.m.row(0).asDiagonal()) : a.m;
  finite(m, key);
  if (n < 0 && m.rows() != m.cols())
    throw InvalidArgument(key, "must be square, got " + shape_text(m.rows(), m.cols()));
  if (n >= 0) shape(m, n, n, key);
  return m;
}

Mat row_matrix(const ConfigValue& v, const std::string& key) {
  Mat m = array(v, key).m;
  finite(m, key);
  return m;
}

Mat input_matrix(const ConfigValue& v, const std::string& key, long nx) {
  Array a = array(v, key);
  finite(a.m, key);
  // Only a flat list is read as a column; a matrix is taken as written (never transposed).
  if (a.ndim == 1 && nx != 1) a.m.transposeInPlace();
  if (nx >= 0 && a.m.rows() != nx)
    throw InvalidArgument(key, "expected " + std::to_string(nx) + " rows (one per state, nx x nu), got shape " +
                                   shape_text(a.m.rows(), a.m.cols()) +
                                   (a.m.cols() == nx ? ": is it transposed?" : ""));
  return a.m;
}

namespace {

Vec vector(const ConfigValue& v, const std::string& key, long size = -1) {
  Array a = array(v, key);
  if (a.ndim == 2) throw InvalidArgument(key, "expected a vector, got shape " + shape_text(a.m.rows(), a.m.cols()));
  Vec out = a.m.row(0).transpose();
  finite(out, key);
  if (size >= 0 && out.size() != size)
    throw InvalidArgument(key, "expected " + std::to_string(size) + " entries, got " + std::to_string(out.size()));
  return out;
}

// A list of strings (the [names] keys); null: none given.
std::vector<std::string> strings(const ConfigValue& v, const std::string& key) {
  std::vector<std::string> out;
  if (v.is_null()) return out;
  if (!v.is(Kind::List)) throw InvalidArgument(key, "expected a list of strings, got " + describe(v));
  for (const auto& e : v.as_list()) out.push_back(printable(text(e, key), key));
  return out;
}

LinearModel model_of(const ConfigValue& m) {
  const auto kind = m.find("kind")->as_string();  // choices checked by complete_config
  if (kind == "double-integrator") return double_integrator();
  if (kind == "clohessy-wiltshire") {
    CwVariant variant{};
    enum_from_name(kCwVariantNames, m.find("variant")->as_string(), variant);
    return clohessy_wiltshire(number(*m.find("mu"), "model.mu"), number(*m.find("orbit_radius"), "model.orbit_radius"),
                              variant);
  }
  if (m.find("A")->is_null() || m.find("B")->is_null() || m.find("C")->is_null())
    throw InvalidArgument("model", "kind 'custom' needs A, B and C");
  return linear_model(*m.find("A"), *m.find("B"), *m.find("C"), "model.");
}

// numpy.interp(t, xp, fp) for one t, operation for operation (bit-identical results).
double interp(double t, const Vec& xp, const Vec& fp) {
  const long n = xp.size();
  if (n == 1) return fp(0);  // left, right and the value are the same
  if (t < xp(0)) return fp(0);
  if (t > xp(n - 1)) return fp(n - 1);
  if (t == xp(n - 1)) return fp(n - 1);
  long j = static_cast<long>(std::upper_bound(xp.data(), xp.data() + n, t) - xp.data()) - 1;  // xp[j] <= t < xp[j+1]
  if (xp(j) == t) return fp(j);
  const double slope = (fp(j + 1) - fp(j)) / (xp(j + 1) - xp(j));
  double y = slope * (t - xp(j)) + fp(j);
  if (std::isnan(y)) {
    y = slope * (t - xp(j + 1)) + fp(j + 1);
    if (std::isnan(y) && fp(j) == fp(j + 1)) y = fp(j);
  }
  return y;
}

// The reference interpolated to every step (nx x (steps + 1)); its memory is checked
// against the machine's before it is allocated.
Mat reference_of(const ConfigValue& ref, const Scenario& s, long nx) {
  const long steps = s.steps;
  const double dt = s.dt;
  const auto check_memory_of_reference = [&](const char* key) {
    check_memory(reference_memory_bytes(nx, steps), key, "the reference", s, "shorten t_final or raise dt");
  };
  if (!ref.find("x")->is_null()) {
    const Vec x = vector(*ref.find("x"), "reference.x", nx);
    check_memory_of_reference("reference.x");
    return x.replicate(1, steps + 1);
  }
  const ConfigValue &times = *ref.find("times"), &values = *ref.find("values");
  if (times.is_null() && values.is_null()) return Mat();
  if (times.is_null() || values.is_null()) throw InvalidArgument("reference", "'times' and 'values' go together");
  const Vec xp = vector(times, "reference.times");
  Array v = array(values, "reference.values");
  if (v.ndim != 2 || v.m.rows() != xp.size() || v.m.cols() != nx)
    throw InvalidArgument("reference.values", "expected shape " + shape_text(xp.size(), nx) + ", got " +
                                                  (v.ndim == 2 ? shape_text(v.m.rows(), v.m.cols())
                                                               : "(" + std::to_string(v.m.cols()) + ",)"));
  for (long i = 0; i + 1 < xp.size(); ++i)
    if (!(xp(i + 1) > xp(i))) throw InvalidArgument("reference.times", "must be strictly increasing");
  check_memory_of_reference("reference.values");
  Mat out(nx, steps + 1);
  for (long i = 0; i < nx; ++i) {
    const Vec fp = v.m.col(i);
    for (long k = 0; k <= steps; ++k) out(i, k) = interp(static_cast<double>(k) * dt, xp, fp);
  }
  return out;
}

double positive(const ConfigValue& v, const std::string& key) {
  const double x = number(v, key);
  if (!(std::isfinite(x) && x > 0)) {
    std::ostringstream os;
    os << "must be a positive finite number, got " << x;
    throw InvalidArgument(key, os.str());
  }
  return x;
}

// Python's int(round(x)) as CPython computes it: nearest, exact halves to even.
long round_half_even(double x, const std::string& key) {
  if (!(x < 1e12)) throw InvalidArgument(key, "t_final / dt gives too many steps");
  double r = std::round(x);
  if (std::abs(x - r) == 0.5) r = 2.0 * std::round(x / 2.0);
  return static_cast<long>(r);
}

std::vector<Outlier> outliers_of(const ConfigValue& list) {
  std::vector<Outlier> out;
  for (const auto& e : list.as_list()) {
    const std::string at = "faults.outliers[" + std::to_string(out.size()) + "]";
    out.push_back({number(*e.find("t"), at + ".t"), number(*e.find("factor"), at + ".factor")});
  }
  return out;
}

std::vector<Silencing> silencing_of(const ConfigValue& list) {
  std::vector<Silencing> out;
  for (const auto& e : list.as_list()) {
    const std::string at = "faults.silencing[" + std::to_string(out.size()) + "]";
    Silencing s;
    s.t = number(*e.find("t"), at + ".t");
    s.fraction = number(*e.find("fraction"), at + ".fraction");
    const ConfigValue& neurons = *e.find("neurons");
    if (!neurons.is(Kind::List)) throw InvalidArgument(at + ".neurons", "expected a list of neuron indices");
    for (const auto& i : neurons.as_list()) s.neurons.push_back(int32(i, at + ".neurons"));
    out.push_back(s);
  }
  return out;
}

// Lists of tables: each entry a table of the item keys, required ones present, defaults
// filled in.
ConfigValue complete_items(const ConfigValue& v, const FieldInfo& f) {
  const std::string key = f.dotted();
  if (!v.is(Kind::List)) throw InvalidArgument(key, "expected a list of tables, got " + describe(v));
  ConfigValue out = ConfigValue::list();
  for (size_t i = 0; i < v.as_list().size(); ++i) {
    const auto& e = v.as_list()[i];
    const std::string at = key + "[" + std::to_string(i) + "]";
    if (!e.is(Kind::Table)) throw InvalidArgument(at, "expected a table");
    std::vector<std::string> keys;
    for (const auto& item : f.items) keys.push_back(item.key);
    for (const auto& kv : e.as_table())
      if (std::find(keys.begin(), keys.end(), kv.first) == keys.end())
        throw InvalidArgument(at + "." + kv.first,
                              did_you_mean(kv.first, keys) + "unknown key (known: " + short_list(keys) + ")");
    ConfigValue filled = ConfigValue::table();
    for (const auto& item : f.items) {
      const ConfigValue* given = e.find(item.key);
      if (!given && item.required) throw InvalidArgument(at + "." + item.key, "required but missing");
      filled.set(item.key, given ? *given : item.default_value);
    }
    out.as_list().push_back(filled);
  }
  return out;
}

// Every plain scalar row (one with a member): read, type-checked and converted from the
// table alone.
void scalar_rows(const ConfigValue& c, Scenario& s) {
  for (const auto& f : scenario_fields()) {
    const ScalarMember& m = f.member;
    if (!m) continue;
    const std::string key = f.dotted();
    const ConfigValue& v = f.section.empty() ? *c.find(f.key) : *c.find(f.section)->find(f.key);
    if (m.real)
      m.real(s) = number(v, key);
    else if (m.integer)
      m.integer(s) = int32(v, key);
    else if (m.flag)
      m.flag(s) = flag(v, key);
    else if (!v.is(Kind::String) || !m.set_name(s, v.as_string())) {
      std::string names;
      for (const auto& n : f.choices) names += (names.empty() ? "" : ", ") + n;
      throw InvalidArgument(key, describe(v) + " is not one of " + names);
    }
  }
}

}  // namespace

Scenario scenario_from_config(const ConfigValue& raw) {
  const ConfigValue c = complete_config(raw);
  auto get = [&c](const char* section, const char* key) -> const ConfigValue& {
    return *c.find(section)->find(key);
  };
  Scenario s;
  s.name = printable(text(*c.find("name"), "name"), "name");  // the text form quotes it whole
  printable(text(*c.find("description"), "description"), "description");
  s.model = model_of(*c.find("model"));
  const long nx = s.model.nx(), nu = s.model.nu(), nz = s.model.nz();
  s.dt = positive(get("simulation", "dt"), "simulation.dt");
  const double t_final = positive(get("simulation", "t_final"), "simulation.t_final");
  s.steps = round_half_even(t_final / s.dt, "simulation.t_final");
  scalar_rows(c, s);  // the rows below have shape rules or cross-field logic
  s.x0 = vector(get("simulation", "x0"), "simulation.x0", nx);
  const ConfigValue& xhat0 = get("simulation", "xhat0");
  s.xhat0 = xhat0.is_null() ? s.x0 : vector(xhat0, "simulation.xhat0", nx);
  s.P0 = square_matrix(get("simulation", "P0"), "simulation.P0", nx);
  s.Qc = square_matrix(get("controller", "Qc"), "controller.Qc", nx);
  s.Rc = square_matrix(get("controller", "Rc"), "controller.Rc", nu);
  s.noise.Q = square_matrix(get("noise", "Q"), "noise.Q", nx);
  s.noise.R = square_matrix(get("noise", "R"), "noise.R", nz);
  auto& n = s.network;
  const ConfigValue& u_max = get("controller", "u_max");
  if (!u_max.is_null()) s.u_max = vector(u_max, "controller.u_max", nu);
  const ConfigValue& scale = get("network", "state_scale");
  const bool auto_scale = scale.is(Kind::String);
  if (auto_scale && scale.as_string() != "auto")
    throw InvalidArgument("network.state_scale", "expected a vector or \"auto\", got " + describe(scale));
  if (!auto_scale && !scale.is_null()) n.state_scale = vector(scale, "network.state_scale", nx);
  for (const char* key : {"D", "Dbar"}) {
    const ConfigValue& d = get("network", key);
    if (d.is_null()) continue;
    const std::string name = std::string("network.") + key;
    Mat m = row_matrix(d, name);
    shape(m, nx, n.N, name);
    (std::string(key) == "D" ? n.D : n.Dbar) = m;
  }
  s.x_ref = reference_of(*c.find("reference"), s, nx);
  s.state_names = strings(get("names", "states"), "names.states");
  s.input_names = strings(get("names", "inputs"), "names.inputs");
  s.output_names = strings(get("names", "outputs"), "names.outputs");
  s.noise.outliers = outliers_of(complete_items(get("faults", "outliers"), *find_field("faults", "outliers")));
  n.silencing = silencing_of(complete_items(get("faults", "silencing"), *find_field("faults", "silencing")));
  s.validate();
  if (auto_scale) {  // needs the model, noise, weights, P0 and reference, validated above
    n.state_scale = auto_state_scale(s);
    n.state_scale_auto = true;
    n.Dbar_scale = n.D_scale;  // the desired state coded as finely as the estimate (theory.md section 9)
  }
  return s;
}

}  // namespace snnctrl
