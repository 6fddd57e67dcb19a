#include "model.hpp"

namespace snnctrl::fmu {

std::string element_name(const Variable& v, std::size_t i) {
  if (v.ndims == 0) return v.name;
  if (v.ndims == 1) return v.name + "[" + std::to_string(i + 1) + "]";
  const long r = static_cast<long>(i) % v.rows, c = static_cast<long>(i) / v.rows;
  return v.name + "[" + std::to_string(r + 1) + "," + std::to_string(c + 1) + "]";
}

void put_blob(ByteWriter& w, const std::string& bytes) { w.put(std::vector<char>(bytes.begin(), bytes.end())); }

std::string get_blob(ByteReader& r) {
  std::vector<char> v;
  r.get(v);
  return std::string(v.begin(), v.end());
}

}  // namespace snnctrl::fmu
