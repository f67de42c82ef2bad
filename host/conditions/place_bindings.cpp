#include "host/conditions/place_bindings.hpp"

#include "host/murml/values.hpp"

namespace coverbal::conditions {

std::map<std::string, std::string> placeBindings(const Scenario& s, const murml::TaskSpace& ts) {
  std::map<std::string, std::string> out;
  for (const Place& p : s.places) out[p.name] = murml::format(ts.locationOfPoint_W(p.p_W_m));
  return out;
}

}  // namespace coverbal::conditions
