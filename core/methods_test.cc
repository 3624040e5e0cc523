// The method table (core/methods.h) against what the solvers do.
#include "core/methods.h"

#include <set>
#include <string>

#include <gtest/gtest.h>

#include "core/calibration.h"
#include "core/error.h"
#include "core/hand_eye.h"
#include "core/simulator.h"

namespace spherecal {
namespace {

TEST(MethodsTest, EveryMethodOnceTheDefaultFirst) {
  std::set<Method> seen;
  std::set<std::string> names;
  for (const MethodInfo& m : Methods()) {
    EXPECT_TRUE(seen.insert(m.method).second) << m.name;
    EXPECT_TRUE(names.insert(m.name).second) << m.name;
    EXPECT_EQ(&InfoOf(m.method), &m);
    EXPECT_EQ(FindMethod(m.name), &m);
  }
  EXPECT_EQ(seen.size(), 4u);
  EXPECT_EQ(Methods().front().method, CalibrationOptions().method);
  EXPECT_EQ(FindMethod("EIV"), nullptr);
  EXPECT_EQ(MethodNames(), "eiv, paper, joint or closed_form");
}

// The defaults are the solvers' own, and each method runs with what the table says: its loss
// in the result, a calibrated sigma only where it has one, the radius refused where it cannot
// be estimated, the unknown name refused with the list.
TEST(MethodsTest, TableMatchesWhatEachMethodDoes) {
  EXPECT_EQ(FindMethod("eiv")->default_loss, EivOptions().loss);
  EXPECT_EQ(FindMethod("eiv")->default_max_iterations, EivOptions().refine.max_iterations);
  EXPECT_EQ(FindMethod("joint")->default_loss, PointFitOptions().loss);
  EXPECT_DOUBLE_EQ(FindMethod("joint")->default_loss_scale_sigma, 5.0);  // 0.1 mm / 0.02 mm.
  const SimulatedSession s = Simulate(SimulatorOptions());
  for (const MethodInfo& m : Methods()) {
    CalibrationOptions o;
    o.method = m.method;
    const CalibrationResult r = Calibrate(s.session, o);
    EXPECT_EQ(r.method, m.name);
    if (!m.default_loss) {
      EXPECT_EQ(r.robust_loss, "") << m.name;
    } else {
      char expected[64];
      std::snprintf(expected, sizeof(expected), "%s at %g sigma", RobustLossName(*m.default_loss),
                    m.default_loss_scale_sigma);
      EXPECT_EQ(r.robust_loss, expected) << m.name;
    }
    EXPECT_EQ(r.sigma_includes_robot, m.calibrated_sigma && r.has_std) << m.name;
    o.estimate_radius = true;
    std::string error;
    EXPECT_EQ(o.IsValid(&error), m.can_estimate_radius) << m.name << ": " << error;
  }
  // A name not in the table is refused where it enters (the flag, review.json), naming it.
  try {
    ParseMethod("ransac", "--method");
    FAIL() << "an unknown method was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--method: 'ransac' is unknown; expected eiv, paper, joint or closed_form");
  }
  for (const MethodInfo& m : Methods()) {
    EXPECT_EQ(ParseMethod(m.name, "--method"), m.method);
    EXPECT_EQ(MethodName(m.method), m.name);
  }
}

}  // namespace
}  // namespace spherecal
