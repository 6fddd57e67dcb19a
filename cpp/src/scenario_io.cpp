#include "snnctrl/scenario_io.hpp"

#include "snnctrl/scenario_schema.hpp"

#include <cstdio>
#include <map>
#include <sstream>
#include <vector>

namespace snnctrl {

namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Writer and reader share one list of fields (visit_fields), so they cannot drift.
struct Writer {
  std::ostringstream out;
  void operator()(const char* key, double& v) { out << key << ' ' << num(v) << '\n'; }
  void operator()(const char* key, long& v) { out << key << ' ' << v << '\n'; }
  void operator()(const char* key, int& v) { out << key << ' ' << v << '\n'; }
  void operator()(const char* key, bool& v) { out << key << ' ' << (v ? 1 : 0) << '\n'; }
  void operator()(const char* key, std::string& v) { out << key << ' ' << v << '\n'; }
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

struct Reader {
  std::map<std::string, std::vector<std::string>> fields;
  std::vector<std::string>& get(const char* key) {
    auto it = fields.find(key);
    if (it == fields.end()) throw InvalidArgument(key, "missing from the scenario text");
    return it->second;
  }
  static double to_double(const std::string& s, const char* key) {
    try {
      size_t pos = 0;
      double v = std::stod(s, &pos);
      if (pos != s.size()) throw std::invalid_argument(s);
      return v;
    } catch (const std::exception&) {
      throw InvalidArgument(key, "not a number: '" + s + "'");
    }
  }
  void operator()(const char* key, double& v) { v = to_double(get(key).at(0), key); }
  void operator()(const char* key, long& v) { v = static_cast<long>(to_double(get(key).at(0), key)); }
  void operator()(const char* key, int& v) { v = static_cast<int>(to_double(get(key).at(0), key)); }
  void operator()(const char* key, bool& v) { v = to_double(get(key).at(0), key) != 0; }
  void operator()(const char* key, std::string& v) {
    auto& t = get(key);
    v = t.empty() ? "" : t[0];
  }
  void operator()(const char* key, Mat& m) {
    auto& t = get(key);
    if (t.size() < 2) throw InvalidArgument(key, "matrix needs rows and cols");
    const long r = static_cast<long>(to_double(t[0], key)), c = static_cast<long>(to_double(t[1], key));
    if (r < 0 || c < 0 || static_cast<long>(t.size()) != 2 + r * c)
      throw InvalidArgument(key, "matrix has the wrong number of entries");
    m.resize(r, c);
    for (long j = 0; j < c; ++j)
      for (long i = 0; i < r; ++i) m(i, j) = to_double(t[2 + j * r + i], key);
  }
  void operator()(const char* key, Vec& v) {
    Mat m;
    (*this)(key, m);
    v = m.size() ? Vec(Eigen::Map<Vec>(m.data(), m.size())) : Vec();
  }
  void operator()(const FieldInfo& f, Scenario& s) {
    const std::string key = f.dotted();
    const ScalarMember& m = f.member;
    if (m.real) (*this)(key.c_str(), m.real(s));
    else if (m.integer) (*this)(key.c_str(), m.integer(s));
    else if (m.flag) (*this)(key.c_str(), m.flag(s));
    else {
      const std::string& name = get(key.c_str()).at(0);
      if (!m.set_name(s, name)) throw InvalidArgument(key, "unknown value '" + name + "'");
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
  w.out << "# snnctrl scenario v1\n";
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
  std::vector<std::vector<std::string>> silencing;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key, tok;
    ls >> key;
    std::vector<std::string> toks;
    while (ls >> tok) toks.push_back(tok);
    if (key == "silencing")
      silencing.push_back(toks);
    else
      r.fields[key] = toks;
  }
  Scenario s;
  Mat A, B, C;
  visit_fields(r, s, A, B, C);
  s.model = LinearModel(A, B, C);
  Mat out;
  r("outliers", out);
  if (out.size() && out.rows() != 2) throw InvalidArgument("outliers", "expected 2 rows");
  for (long j = 0; j < out.cols(); ++j) s.noise.outliers.push_back({out(0, j), out(1, j)});
  for (const auto& t : silencing) {
    if (t.size() < 3) throw InvalidArgument("silencing", "expected t, fraction, count");
    Silencing e;
    e.t = Reader::to_double(t[0], "silencing");
    e.fraction = Reader::to_double(t[1], "silencing");
    const size_t count = static_cast<size_t>(Reader::to_double(t[2], "silencing"));
    if (t.size() != 3 + count) throw InvalidArgument("silencing", "wrong number of neuron indices");
    for (size_t i = 0; i < count; ++i) e.neurons.push_back(static_cast<int>(Reader::to_double(t[3 + i], "silencing")));
    s.network.silencing.push_back(e);
  }
  s.validate();
  return s;
}

}  // namespace snnctrl
