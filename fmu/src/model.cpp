#include "model.hpp"

namespace snnctrl::fmu {

void put_blob(ByteWriter& w, const std::string& bytes) { w.put(std::vector<char>(bytes.begin(), bytes.end())); }

std::string get_blob(ByteReader& r) {
  std::vector<char> v;
  r.get(v);
  return std::string(v.begin(), v.end());
}

}  // namespace snnctrl::fmu
