#include "snnctrl/scenario_io.hpp"

#include "snnctrl/scenario_schema.hpp"

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <vector>

namespace snnctrl {

namespace {

// The first line of every text; a reader of another version refuses the text.
const char* const kHeader = "# snnctrl scenario v2";

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A string as one token: in double quotes, with backslash, quote and every control byte
// as \xHH, so that no string can end its line or split into more tokens.
std::string quoted(const std::string& v) {
  std::string out = "\"";
  for (unsigned char c : v) {
    if (c == '\\' || c == '"' || c < 0x20 || c == 0x7f) {
      char buf[5];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

// Writer and reader share one list of fields (visit_fields), so they cannot drift.
struct Writer {
  std::ostringstream out;
  void operator()(const char* key, double& v) { out << key << ' ' << num(v) << '\n'; }
  void operator()(const char* key, long& v) { out << key << ' ' << v << '\n'; }
  void operator()(const char* key, int& v) { out << key << ' ' << v << '\n'; }
  void operator()(const char* key, bool& v) { out << key << ' ' << (v ? 1 : 0) << '\n'; }
  void operator()(const char* key, std::string& v) { out << key << ' ' << quoted(v) << '\n'; }
  void operator()(const char* key, Mat& m) {
    out << key << ' ' << m.rows() << ' ' << m.cols();
    for (long j = 0; j < m.cols(); ++j)
      for (long i = 0; i < m.rows(); ++i) out << ' ' << num(m(i, j));
    out << '\n';
  }
  void operator()(const char* key, Vec& v) {
    Mat m = v;
    (*this)(key, m);
  }
  // An optional list of strings: "key n "a" "b"", left out when empty.
  void operator()(const char* key, std::vector<std::string>& v) {
    if (v.empty()) return;
    out << key << ' ' << v.size();
    for (const auto& e : v) out << ' ' << quoted(e);
    out << '\n';
  }
  // A plain scalar row of the field table, under its dotted name.
  void operator()(const FieldInfo& f, Scenario& s) {
    const std::string key = f.dotted();
    const ScalarMember& m = f.member;
    if (m.real) (*this)(key.c_str(), m.real(s));
    else if (m.integer) (*this)(key.c_str(), m.integer(s));
    else if (m.flag) (*this)(key.c_str(), m.flag(s));
    else {
      const std::string name = m.get_name(s);
      if (!name.empty()) out << key << ' ' << name << '\n';
    }
  }
};

// One token of a line: a bare word or a quoted string (unescaped).
struct Token {
  std::string text;
  bool quoted;
};

// Splits a line the writer wrote; anything else (two spaces, a stray quote, an unknown
// escape, an unterminated string) is an error. The caller checks the canonical form.
std::vector<Token> split(const std::string& line, const std::string& where) {
  std::vector<Token> out;
  size_t i = 0;
  while (i < line.size()) {
    if (!out.empty()) {
      if (line[i] != ' ') throw InvalidArgument(where, "malformed line");
      ++i;
    }
    Token t{"", i < line.size() && line[i] == '"'};
    if (t.quoted) {
      for (++i;; ++i) {
        if (i >= line.size()) throw InvalidArgument(where, "unterminated string");
        const char c = line[i];
        if (c == '"') {
          ++i;
          break;
        }
        if (c != '\\') {
          t.text += c;
          continue;
        }
        if (i + 3 >= line.size() || line[i + 1] != 'x' || !std::isxdigit(static_cast<unsigned char>(line[i + 2])) ||
            !std::isxdigit(static_cast<unsigned char>(line[i + 3])))
          throw InvalidArgument(where, "bad escape in a string");
        t.text += static_cast<char>(std::stoi(line.substr(i + 2, 2), nullptr, 16));
        i += 3;
      }
    } else {
      const size_t e = line.find(' ', i);
      t.text = line.substr(i, e == std::string::npos ? std::string::npos : e - i);
      i += t.text.size();
      if (t.text.empty()) throw InvalidArgument(where, "malformed line");
    }
    out.push_back(std::move(t));
  }
  return out;
}

std::string joined(const std::vector<Token>& toks) {
  std::string out;
  for (const auto& t : toks) out += (out.empty() ? "" : " ") + (t.quoted ? quoted(t.text) : t.text);
  return out;
}

// Reads back only what the writer writes: every number must be in the writer's own
// form (num() for doubles, decimal for integers), integers in their type's range,
// matrices with as many entries as their header says, every key known and present once.
struct Reader {
  std::map<std::string, std::vector<Token>> fields;
  std::set<std::string> used;
  std::vector<Token>& get(const char* key) {
    auto it = fields.find(key);
    if (it == fields.end()) throw InvalidArgument(key, "missing from the scenario text");
    used.insert(key);
    return it->second;
  }
  const std::string& single(const char* key) {
    auto& t = get(key);
    if (t.size() != 1 || t[0].quoted) throw InvalidArgument(key, "expected one value");
    return t[0].text;
  }
  static double to_double(const std::string& s, const std::string& key) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || num(v) != s)
      throw InvalidArgument(key, "not a number in the scenario text's form: '" + s + "'");
    return v;
  }
  static long to_long(const std::string& s, const std::string& key, long lo, long hi) {
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || errno != 0 || end != s.c_str() + s.size() || std::to_string(v) != s || v < lo || v > hi)
      throw InvalidArgument(key, "not an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]: '" + s + "'");
    return static_cast<long>(v);
  }
  static int to_int(const std::string& s, const std::string& key) {
    return static_cast<int>(to_long(s, key, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
  }
  void operator()(const char* key, double& v) { v = to_double(single(key), key); }
  void operator()(const char* key, long& v) {
    v = to_long(single(key), key, std::numeric_limits<long>::min(), std::numeric_limits<long>::max());
  }
  void operator()(const char* key, int& v) { v = to_int(single(key), key); }
  void operator()(const char* key, bool& v) { v = to_long(single(key), key, 0, 1) != 0; }
  void operator()(const char* key, std::string& v) {
    auto& t = get(key);
    if (t.size() != 1 || !t[0].quoted) throw InvalidArgument(key, "expected one quoted string");
    v = t[0].text;
  }
  void operator()(const char* key, Mat& m) {
    auto& t = get(key);
    if (t.size() < 2) throw InvalidArgument(key, "matrix needs rows and cols");
    const long max = std::numeric_limits<long>::max();
    const long r = to_long(t[0].text, key, 0, max), c = to_long(t[1].text, key, 0, max);
    const long entries = static_cast<long>(t.size()) - 2;
    if ((c == 0 ? entries != 0 : (r > entries / c || r * c != entries)))
      throw InvalidArgument(key, "matrix has the wrong number of entries");
    m.resize(r, c);
    for (long j = 0; j < c; ++j)
      for (long i = 0; i < r; ++i) {
        if (t[2 + j * r + i].quoted) throw InvalidArgument(key, "expected numbers");
        m(i, j) = to_double(t[2 + j * r + i].text, key);
      }
  }
  void operator()(const char* key, Vec& v) {
    Mat m;
    (*this)(key, m);
    // The writer writes a vector as n x 1 (an empty one as 0 1): any other shape is not its text.
    if (m.cols() != 1) throw InvalidArgument(key, "a vector is written as n 1");
    v = m.size() ? Vec(Eigen::Map<Vec>(m.data(), m.size())) : Vec();
  }
  // An optional list of strings (absent: empty).
  void operator()(const char* key, std::vector<std::string>& v) {
    v.clear();
    if (!fields.count(key)) return;
    auto& t = get(key);
    if (t.empty() || t[0].quoted) throw InvalidArgument(key, "expected a count and quoted strings");
    const long n = to_long(t[0].text, key, 1, static_cast<long>(t.size()) - 1);
    if (static_cast<long>(t.size()) != n + 1) throw InvalidArgument(key, "wrong number of strings");
    for (long i = 1; i <= n; ++i) {
      if (!t[i].quoted) throw InvalidArgument(key, "expected quoted strings");
      v.push_back(t[i].text);
    }
  }
  void operator()(const FieldInfo& f, Scenario& s) {
    const std::string key = f.dotted();
    const ScalarMember& m = f.member;
    if (m.real) (*this)(key.c_str(), m.real(s));
    else if (m.integer) (*this)(key.c_str(), m.integer(s));
    else if (m.flag) (*this)(key.c_str(), m.flag(s));
    else if (fields.count(key)) {
      const std::string& name = single(key.c_str());
      if (!m.set_name(s, name)) throw InvalidArgument(key, "unknown value '" + name + "'");
    } else if (!m.get_name(s).empty()) {  // the writer leaves out only a value without a name
      throw InvalidArgument(key, "missing from the scenario text");
    }
  }
};

// The fields with their own form (matrices, vectors, the model, steps) one by one, then
// the plain scalar rows from the table.
template <class V>
void visit_fields(V& v, Scenario& s, Mat& A, Mat& B, Mat& C) {
  v("name", s.name);
  v("A", A);
  v("B", B);
  v("C", C);
  v("dt", s.dt);
  v("steps", s.steps);
  v("x0", s.x0);
  v("xhat0", s.xhat0);
  v("P0", s.P0);
  v("Qc", s.Qc);
  v("Rc", s.Rc);
  v("Q", s.noise.Q);
  v("R", s.noise.R);
  auto& n = s.network;
  v("controller.u_max", s.u_max);
  v("network.state_scale", n.state_scale);
  v("network.D", n.D);
  v("network.Dbar", n.Dbar);
  v("x_ref", s.x_ref);
  v("names.states", s.state_names);
  v("names.inputs", s.input_names);
  v("names.outputs", s.output_names);
  // Every plain scalar row of the field table (scenario_schema.cpp), under section.key.
  for (const auto& f : scenario_fields())
    if (f.member) v(f, s);
}

// Lists (outliers, silencing) as flat matrices: one column per event.
Mat outliers_matrix(const Scenario& s) {
  Mat m(2, s.noise.outliers.size());
  for (size_t j = 0; j < s.noise.outliers.size(); ++j) m.col(j) << s.noise.outliers[j].t, s.noise.outliers[j].factor;
  return m;
}

}  // namespace

std::string scenario_to_text(const Scenario& s0) {
  Scenario s = s0;
  Mat A = s.model.A, B = s.model.B, C = s.model.C;
  Writer w;
  w.out << kHeader << '\n';
  visit_fields(w, s, A, B, C);
  Mat out = outliers_matrix(s);
  w("outliers", out);
  for (const auto& e : s.network.silencing) {
    w.out << "silencing " << num(e.t) << ' ' << num(e.fraction) << ' ' << e.neurons.size();
    for (int i : e.neurons) w.out << ' ' << i;
    w.out << '\n';
  }
  return w.out.str();
}

Scenario scenario_from_text(const std::string& text) {
  Reader r;
  std::vector<std::vector<Token>> silencing;
  if (text.empty() || text.back() != '\n') throw InvalidArgument("scenario text", "does not end with a newline");
  size_t pos = 0;
  for (long lineno = 1; pos < text.size(); ++lineno) {
    const size_t eol = text.find('\n', pos);
    const std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    const std::string where = "scenario text line " + std::to_string(lineno);
    if (lineno == 1) {
      if (line != kHeader) throw InvalidArgument(where, "expected the header '" + std::string(kHeader) + "'");
      continue;
    }
    std::vector<Token> toks = split(line, where);
    if (toks.empty() || toks[0].quoted || joined(toks) != line) throw InvalidArgument(where, "malformed line");
    const std::string key = toks[0].text;
    toks.erase(toks.begin());
    if (key == "silencing")
      silencing.push_back(toks);
    else if (!r.fields.emplace(key, toks).second)
      throw InvalidArgument(key, "appears twice in the scenario text");
  }
  Scenario s;
  Mat A, B, C;
  visit_fields(r, s, A, B, C);
  s.model = LinearModel(A, B, C);
  Mat out;
  r("outliers", out);
  for (const auto& kv : r.fields)
    if (!r.used.count(kv.first)) throw InvalidArgument(kv.first, "unknown key in the scenario text");
  if (out.rows() != 2) throw InvalidArgument("outliers", "expected 2 rows (the writer writes 2 n)");
  for (long j = 0; j < out.cols(); ++j) s.noise.outliers.push_back({out(0, j), out(1, j)});
  for (const auto& t : silencing) {
    if (t.size() < 3) throw InvalidArgument("silencing", "expected t, fraction, count");
    for (const auto& tok : t)
      if (tok.quoted) throw InvalidArgument("silencing", "expected numbers");
    Silencing e;
    e.t = Reader::to_double(t[0].text, "silencing");
    e.fraction = Reader::to_double(t[1].text, "silencing");
    const long count = Reader::to_long(t[2].text, "silencing", 0, static_cast<long>(t.size()) - 3);
    if (static_cast<long>(t.size()) != 3 + count) throw InvalidArgument("silencing", "wrong number of neuron indices");
    for (long i = 0; i < count; ++i) e.neurons.push_back(Reader::to_int(t[3 + i].text, "silencing"));
    s.network.silencing.push_back(e);
  }
  s.validate();
  return s;
}

}  // namespace snnctrl
