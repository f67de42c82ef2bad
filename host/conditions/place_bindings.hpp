// The scenario's places as MURML placeholder bindings: `$name` → the numeric MURML location whose
// point in the robot's torso frame W is the place (murml::TaskSpace::locationOfPoint_W, so the cm
// of the virtual human are scaled by the robot's reach and land exactly on the place again).
#pragma once

#include <map>
#include <string>

#include "host/conditions/scenario.hpp"
#include "host/murml/task_space.hpp"

namespace coverbal::conditions {

// One binding per place of the scenario, for murml::bind().
std::map<std::string, std::string> placeBindings(const Scenario& s, const murml::TaskSpace& ts);

}  // namespace coverbal::conditions
