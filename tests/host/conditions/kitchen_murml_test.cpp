// Every MURML file of the kitchen scenario passes the MURML parser with no error, and binds its
// placeholders to the scenario's places through TaskSpace::locationOfPoint_W on the reference
// robot: after binding, every pointed-at or looked-at place is exactly the place in W.
#include <gtest/gtest.h>

#include <functional>
#include <set>

#include "host/conditions/place_bindings.hpp"
#include "host/conditions/scenario.hpp"
#include "host/murml/parser.hpp"
#include "host/murml/task_space.hpp"
#include "shared/config/hardware_config.hpp"

namespace coverbal::conditions {
namespace {

const model::RobotModel& referenceRobot() {
  static const config::HardwareConfig hw =
      config::loadHardwareConfig(config::referenceHardwarePath());
  static const model::RobotModel m = config::loadRobot(config::referenceUrdfPath(), hw);
  return m;
}

// Every static constraint whose value is still a placeholder (before binding), with its name.
void placeholders(std::vector<murml::Constraint>& cs,
                  std::vector<std::pair<murml::Constraint*, std::string>>& out) {
  for (murml::Constraint& c : cs) {
    placeholders(c.children, out);
    if (c.value) {
      if (const auto* p = std::get_if<murml::Placeholder>(&c.value->data))
        out.emplace_back(&c, p->name);
    }
  }
}

TEST(KitchenMurml, EveryFileParsesWithoutErrorsAndBindsItsPlacesThroughTheTaskSpace) {
  const Scenario s = loadScenario("examples/kitchen/kitchen.scenario.json");
  const murml::TaskSpace ts(referenceRobot());
  const auto bindings = placeBindings(s, ts);
  ASSERT_EQ(bindings.size(), s.places.size());
  // Numeric MURML vectors are cm of the virtual human, scaled by the robot's reach.
  EXPECT_NEAR(ts.metresPerCm(), ts.bodyReach_m() / murml::TaskSpaceOptions{}.human_reach_m / 100.0,
              1e-15);
  std::set<std::string> used;
  int bound = 0;
  for (const Utterance& u : s.utterances) {
    murml::ParseResult r = murml::parseFile(u.file);
    EXPECT_EQ(r.errorCount(), 0) << u.file;
    for (const auto& d : r.diagnostics)
      if (d.severity == murml::Severity::kError) {
        ADD_FAILURE() << d.str();
      }
    ASSERT_TRUE(r.ok()) << u.file;
    murml::Document& doc = *r.document;
    ASSERT_EQ(doc.utterances.size(), 1u) << u.file;
    std::vector<std::pair<murml::Constraint*, std::string>> ph;
    for (murml::Gesture& g : doc.utterances[0].gestures) placeholders(g.constraints, ph);
    for (const auto& d : murml::bind(doc, bindings)) {
      EXPECT_NE(d.severity, murml::Severity::kError) << d.str();
    }
    for (const auto& [c, name] : ph) {
      const Place* place = s.place(name);
      ASSERT_NE(place, nullptr) << u.file << ": $" << name;
      const auto* loc = std::get_if<murml::Location>(&c->value->data);
      ASSERT_NE(loc, nullptr) << u.file << ": $" << name << " is not a location after binding";
      EXPECT_EQ(loc->form, murml::Location::Form::kVector);
      EXPECT_TRUE(loc->p_B_cm.isApprox((place->p_W_m - ts.origin_W()) / ts.metresPerCm(), 1e-9));
      EXPECT_LT((ts.point_W(*loc) - place->p_W_m).norm(), 1e-9) << u.file << ": $" << name;
      used.insert(name);
      ++bound;
    }
  }
  // Every deictic gesture binds its place: at least one placeholder per deictic.
  int deictic = 0;
  for (const auto& g : s.gestures) deictic += g.type == GestureType::kDeictic;
  EXPECT_GE(bound, deictic);
  for (const auto& g : s.gestures)
    if (g.type == GestureType::kDeictic) {
      EXPECT_TRUE(used.count(g.target)) << g.id;
    }
}

}  // namespace
}  // namespace coverbal::conditions
