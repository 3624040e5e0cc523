// METHOD.md eq. 5's depth, by hand: the one definition the solvers and the verdict use.
#include "core/hand_eye.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

namespace spherecal {
namespace {

TEST(PlaneDepthTest, ThreeFourFiveAndTheFloor) {
  EXPECT_DOUBLE_EQ(PlaneDepth(5.0, 3.0), 4.0);
  EXPECT_DOUBLE_EQ(PlaneDepth(5.0, 0.0), 5.0);
  EXPECT_EQ(PlaneDepth(5.0, 5.0), 0.0);  // The plane touches the sphere.
  EXPECT_EQ(PlaneDepth(5.0, 6.0), 0.0);  // A circle larger than the sphere: no square root.
  EXPECT_EQ(PlaneDepth(1.0, std::sqrt(1.0 - 1e-13)), 0.0);  // Within the floor.
  // With Jets (the radius estimate): dh/dR = R / h = 1.25, dh/dr = -r / h = -0.75.
  using J = ceres::Jet<double, 2>;
  const J h = PlaneDepth(J(5.0, 0), J(3.0, 1));
  EXPECT_DOUBLE_EQ(h.a, 4.0);
  EXPECT_DOUBLE_EQ(h.v[0], 1.25);
  EXPECT_DOUBLE_EQ(h.v[1], -0.75);
  // The sensor-frame centre: circle centre + s h along the normal axis.
  CenterObservation o;
  o.circle_center = Eigen::Vector3d(0.0, 1.0, 2.0);
  o.circle_radius = 3.0;
  o.normal_axis = 0;
  o.side = -1;
  EXPECT_TRUE(o.SensorCenter(5.0).isApprox(Eigen::Vector3d(-4.0, 1.0, 2.0)));
}

}  // namespace
}  // namespace spherecal
