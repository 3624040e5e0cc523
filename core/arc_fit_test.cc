// Tests of FitArc: the truth is always the circle that generated the points.
#include "core/arc_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

namespace spherecal {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kR = 34.75;  // sphere radius, mm

using Points = std::vector<Eigen::Vector2d>;

struct Circle {
  Eigen::Vector2d c;
  double r;
};

Eigen::Vector2d OnCircle(const Circle& k, double deg) {
  const double a = deg * kPi / 180.0;
  return k.c + k.r * Eigen::Vector2d(std::cos(a), std::sin(a));
}

// n points evenly spaced in angle from start_deg over span_deg, plus isotropic Gaussian noise.
Points Arc(const Circle& k, double start_deg, double span_deg, int n, double sigma = 0.0,
           unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma > 0.0 ? sigma : 1.0);
  Points p;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector2d q = OnCircle(k, start_deg + span_deg * i / (n - 1));
    if (sigma > 0.0) {
      q += Eigen::Vector2d(noise(rng), noise(rng));
    }
    p.push_back(q);
  }
  return p;
}

// A sensor-like profile: `arc_n` points equally spaced in y over the visible near side of the
// circle (angles 90° ± half_span_deg, or 270° ± half_span_deg when `below`), then `table_n`
// points on the line z = table_z on both sides of the sphere's shadow, in scan order (increasing
// y). Noise sigma in z only, as a triangulation sensor's.
Points SensorProfile(const Circle& k, double half_span_deg, bool below, int arc_n, int table_n,
                     double table_z, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  const double half_width = k.r * std::sin(half_span_deg * kPi / 180.0);
  const double side = below ? -1.0 : 1.0;
  Points p;
  const int left = table_n / 2;
  for (int i = 0; i < left; ++i) {
    p.emplace_back(k.c.x() - kR - 60.0 + 55.0 * i / std::max(1, left - 1), table_z + noise(rng));
  }
  for (int i = 0; i < arc_n; ++i) {
    const double y = k.c.x() - half_width + 2.0 * half_width * i / (arc_n - 1);
    const double dy = y - k.c.x();
    p.emplace_back(y, k.c.y() + side * std::sqrt(k.r * k.r - dy * dy) + noise(rng));
  }
  for (int i = 0; i < table_n - left; ++i) {
    p.emplace_back(k.c.x() + kR + 5.0 + 55.0 * i / std::max(1, table_n - left - 1),
                   table_z + noise(rng));
  }
  return p;
}

// Cramér–Rao bound of (cx, cy, r) for points at the given noise-free positions with isotropic
// noise sigma: the residual ‖p − c‖ − r has gradient (−u, −1), u the radial unit vector, and
// variance σ² (only the radial noise component matters to first order), so the covariance of
// the maximum-likelihood (= geometric least-squares) fit is σ² (JᵀJ)⁻¹.
Eigen::Vector3d CramerRaoStd(const Points& truth_points, const Circle& k, double sigma) {
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector2d& p : truth_points) {
    const Eigen::Vector2d u = (p - k.c).normalized();
    const Eigen::Vector3d j(-u.x(), -u.y(), -1.0);
    jtj += j * j.transpose();
  }
  return (sigma * sigma * jtj.inverse()).diagonal().cwiseSqrt();
}

void ExpectFinite(const ArcFit& f) {
  EXPECT_TRUE(std::isfinite(f.center.x()) && std::isfinite(f.center.y()));
  EXPECT_TRUE(std::isfinite(f.radius));
  EXPECT_TRUE(std::isfinite(f.rms));
  EXPECT_TRUE(std::isfinite(f.span_deg));
}

// ---------------------------------------------------------------------------------------------
// Options and the residual helper.

TEST(ArcFitOptions, DefaultsAreValid) {
  std::string error = "untouched";
  EXPECT_TRUE(ArcFitOptions().IsValid(&error));
  EXPECT_TRUE(ArcFitOptions().IsValid(nullptr));
}

TEST(ArcFitOptions, EachBadFieldIsNamed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    void (*mutate)(ArcFitOptions*, double);
    double value;
    const char* field;
  };
  const Case cases[] = {
      {[](ArcFitOptions* o, double v) { o->inlier_threshold_mm = v; }, 0.0, "inlier_threshold_mm"},
      {[](ArcFitOptions* o, double v) { o->inlier_threshold_mm = v; }, nan, "inlier_threshold_mm"},
      {[](ArcFitOptions* o, double v) { o->ransac_iterations = static_cast<int>(v); }, 0.0,
       "ransac_iterations"},
      {[](ArcFitOptions* o, double v) { o->min_arc_points = static_cast<int>(v); }, 2.0,
       "min_arc_points"},
      {[](ArcFitOptions* o, double v) { o->min_arc_span_deg = v; }, -1.0, "min_arc_span_deg"},
      {[](ArcFitOptions* o, double v) { o->min_arc_span_deg = v; }, 360.0, "min_arc_span_deg"},
      {[](ArcFitOptions* o, double v) { o->max_r_over_R = v; }, 0.0, "max_r_over_R"},
      {[](ArcFitOptions* o, double v) { o->max_r_over_R = v; }, nan, "max_r_over_R"},
      {[](ArcFitOptions* o, double v) { o->min_r_over_R = v; }, -0.1, "min_r_over_R"},
      {[](ArcFitOptions* o, double v) { o->min_r_over_R = v; }, 1.5, "min_r_over_R"},
  };
  for (const Case& c : cases) {
    ArcFitOptions o;
    c.mutate(&o, c.value);
    std::string error;
    EXPECT_FALSE(o.IsValid(&error)) << c.field;
    EXPECT_NE(error.find(c.field), std::string::npos) << error;
    EXPECT_FALSE(o.IsValid(nullptr));
    // FitArc refuses bad options cleanly, with the same message.
    const ArcFit f = FitArc(Arc({{0, 0}, 30}, 30, 120, 100), kR, o);
    EXPECT_FALSE(f.ok);
    EXPECT_EQ(f.reason, error);
  }
}

TEST(ArcResidual, IsTheAbsoluteRadialDistance) {
  const Eigen::Vector2d c(1.0, 2.0);
  EXPECT_DOUBLE_EQ(CircleResidual({4.0, 6.0}, c, 5.0), 0.0);    // 3-4-5 triangle
  EXPECT_DOUBLE_EQ(CircleResidual({4.0, 6.0}, c, 4.5), 0.5);    // outside
  EXPECT_DOUBLE_EQ(CircleResidual({4.0, 6.0}, c, 5.25), 0.25);  // inside
  EXPECT_DOUBLE_EQ(CircleResidual(c, c, 3.0), 3.0);             // at the centre
}

// ---------------------------------------------------------------------------------------------
// Exact and noisy recovery.

struct ExactCase {
  Circle k;
  double start_deg, span_deg;
  int n;
};

class ArcFitExact : public ::testing::TestWithParam<ExactCase> {};

TEST_P(ArcFitExact, RecoversTheGeneratingCircle) {
  const ExactCase& e = GetParam();
  const Points p = Arc(e.k, e.start_deg, e.span_deg, e.n);
  const ArcFit f = FitArc(p, kR);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_TRUE(f.reason.empty());
  EXPECT_NEAR(f.center.x(), e.k.c.x(), 1e-9);
  EXPECT_NEAR(f.center.y(), e.k.c.y(), 1e-9);
  EXPECT_NEAR(f.radius, e.k.r, 1e-9);
  EXPECT_LT(f.rms, 1e-9);
  EXPECT_NEAR(f.span_deg, e.span_deg, 1e-6);
  EXPECT_EQ(f.points, e.n);
  EXPECT_EQ(f.arc_points, e.n);
  ASSERT_EQ(static_cast<int>(f.inliers.size()), e.n);
  for (int i = 0; i < e.n; ++i) {
    EXPECT_EQ(f.inliers[i], i);
  }
}

INSTANTIATE_TEST_SUITE_P(
    ArcSidesAndSizes, ArcFitExact,
    ::testing::Values(
        // The near side above the centre (sensor z pointing towards the sphere) ...
        ExactCase{{{12.3, -45.6}, 28.1}, 30.0, 120.0, 752},
        // ... and below it (the other sign of z).
        ExactCase{{{12.3, -45.6}, 28.1}, 210.0, 120.0, 752},
        // Sideways and across the ±180° seam of atan2.
        ExactCase{{{-3.0, 250.0}, 20.0}, 130.0, 100.0, 300},
        ExactCase{{{0.0, 0.0}, 30.0}, -40.0, 80.0, 200},
        // Plane near the sphere's edge: small circle, and plane through the centre: r ~ R.
        ExactCase{{{5.0, 80.0}, 8.0}, 40.0, 100.0, 120},
        ExactCase{{{5.0, 80.0}, 34.7}, 200.0, 160.0, 752},
        // Just over R, within max_r_over_R (certified R is a nominal value).
        ExactCase{{{5.0, 80.0}, 35.2}, 20.0, 140.0, 400},
        // Far from the origin, short but accepted arc, minimum point count.
        ExactCase{{{1500.0, -900.0}, 25.0}, 60.0, 25.0, 12}),
    [](const ::testing::TestParamInfo<ExactCase>& info) {
      return "Case" + std::to_string(info.index);
    });

TEST(ArcFit, NoisyArcMatchesCramerRaoBound) {
  // Repeated fits of one arc with fresh noise: the geometric fit is the maximum-likelihood
  // estimator, so its errors follow N(0, CRLB) closely. Derived tolerances: each error within
  // 5 sigma; the mean error within 5 sigma / sqrt(runs); the spread within [0.75, 1.3] of the
  // bound (with 120 runs the sample standard deviation has a relative sd of ~6.5%).
  const Circle k{{4.0, 120.0}, 27.5};
  const double sigma = 0.02;
  const int n = 300, runs = 120;
  const Eigen::Vector3d truth(k.c.x(), k.c.y(), k.r);
  const Eigen::Vector3d crlb = CramerRaoStd(Arc(k, 35.0, 110.0, n), k, sigma);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  double rms_sum = 0.0;
  for (int run = 0; run < runs; ++run) {
    const ArcFit f = FitArc(Arc(k, 35.0, 110.0, n, sigma, 1000 + run), kR);
    ASSERT_TRUE(f.ok) << f.reason;
    ASSERT_EQ(f.arc_points, n);  // the 0.3 mm threshold is 15 sigma: every point is an inlier
    const Eigen::Vector3d err = Eigen::Vector3d(f.center.x(), f.center.y(), f.radius) - truth;
    for (int i = 0; i < 3; ++i) {
      EXPECT_LT(std::abs(err(i)), 5.0 * crlb(i)) << "run " << run;
    }
    sum += err;
    sum2 += err.cwiseProduct(err);
    rms_sum += f.rms;
  }
  const Eigen::Vector3d mean = sum / runs;
  const Eigen::Vector3d sd = (sum2 / runs - mean.cwiseProduct(mean)).cwiseSqrt();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(mean(i)), 5.0 * crlb(i) / std::sqrt(runs)) << i;
    EXPECT_GT(sd(i), 0.75 * crlb(i)) << i;
    EXPECT_LT(sd(i), 1.3 * crlb(i)) << i;
  }
  // RMS of the residuals estimates sigma (3 parameters fitted out of 300 points).
  EXPECT_NEAR(rms_sum / runs, sigma, 0.05 * sigma);
}

TEST(ArcFit, CovarianceIsTheCramerRaoBoundAndMatchesTheScatter) {
  // ArcFit::covariance is sigma_hat^2 (J^T J)^-1 at the fitted circle: against the bound at the
  // true circle and sigma (each standard deviation within 15%: sigma_hat from 300 points has
  // a relative sd of 1/sqrt(2 (n - 3)) = 4%, and J moves with the fitted circle), its
  // correlations within 0.05 of the bound's, and against the
  // fits' own scatter over 200 noise draws (the sample covariance's entries, as correlations
  // and standard deviations: within 3.5 (1 - rho^2) / sqrt(runs) + 0.02, the sampling error of
  // a correlation rho, and [0.8, 1.25]).
  const Circle k{{-6.0, 95.0}, 22.0};
  const double sigma = 0.03;
  const int n = 300, runs = 200;
  const Points clean = Arc(k, 20.0, 80.0, n);
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector2d& p : clean) {
    const Eigen::Vector2d u = (p - k.c).normalized();
    const Eigen::Vector3d j(-u.x(), -u.y(), -1.0);
    jtj += j * j.transpose();
  }
  const Eigen::Matrix3d bound = sigma * sigma * jtj.inverse();
  auto correlation = [](const Eigen::Matrix3d& c, int a, int b) {
    return c(a, b) / std::sqrt(c(a, a) * c(b, b));
  };
  std::vector<Eigen::Vector3d> estimates;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int run = 0; run < runs; ++run) {
    const ArcFit f = FitArc(Arc(k, 20.0, 80.0, n, sigma, 500 + run), kR);
    ASSERT_TRUE(f.ok) << f.reason;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(std::sqrt(f.covariance(i, i)), std::sqrt(bound(i, i)),
                  0.15 * std::sqrt(bound(i, i)))
          << "run " << run << " parameter " << i;
    }
    EXPECT_NEAR(correlation(f.covariance, 0, 1), correlation(bound, 0, 1), 0.05);
    EXPECT_NEAR(correlation(f.covariance, 1, 2), correlation(bound, 1, 2), 0.05);
    estimates.emplace_back(f.center.x(), f.center.y(), f.radius);
    mean += estimates.back() / runs;
  }
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& e : estimates) scatter += (e - mean) * (e - mean).transpose();
  scatter /= runs - 1;
  const ArcFit one = FitArc(Arc(k, 20.0, 80.0, n, sigma, 500), kR);
  for (int i = 0; i < 3; ++i) {
    const double ratio = std::sqrt(scatter(i, i) / one.covariance(i, i));
    EXPECT_GT(ratio, 0.8) << i;
    EXPECT_LT(ratio, 1.25) << i;
  }
  for (const auto& [a, b] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}}) {
    const double rho = correlation(one.covariance, a, b);
    EXPECT_NEAR(correlation(scatter, a, b), rho, 3.5 * (1 - rho * rho) / std::sqrt(runs) + 0.02)
        << a << "," << b;
  }
  // A failed fit carries no information: 100 mm^2 on the diagonal.
  const ArcFit failed = FitArc(Arc(k, 50.0, 5.0, 40), kR);
  ASSERT_FALSE(failed.ok);
  EXPECT_EQ(failed.covariance, Eigen::Matrix3d::Identity() * 1e2);
}

// ---------------------------------------------------------------------------------------------
// Robustness: outliers, a table plane, both sides.

TEST(ArcFit, FindsArcAmongTenPercentOutliers) {
  const Circle k{{-7.0, 95.0}, 29.0};
  const double sigma = 0.02;
  const int n_arc = 680;
  Points p = Arc(k, 30.0, 120.0, n_arc, sigma, 3);
  const Eigen::Vector3d crlb = CramerRaoStd(Arc(k, 30.0, 120.0, n_arc), k, sigma);
  // 10% outliers, uniform over the profile's bounding box grown by 15 mm, spliced into the scan.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(k.c.x() - k.r - 15.0, k.c.x() + k.r + 15.0);
  std::uniform_real_distribution<double> uy(k.c.y() - 15.0, k.c.y() + k.r + 15.0);
  std::uniform_int_distribution<int> where(0, n_arc);
  std::vector<bool> is_outlier(p.size(), false);
  for (int i = 0; i < 76; ++i) {
    const int at = where(rng);
    p.insert(p.begin() + at, Eigen::Vector2d(ux(rng), uy(rng)));
    is_outlier.insert(is_outlier.begin() + at, true);
  }
  const ArcFit f = FitArc(p, kR);
  ASSERT_TRUE(f.ok) << f.reason;
  // An outlier inside the 0.3 mm band is indistinguishable from an arc point; it moves the fit
  // by at most ~0.3 mm / 680, well inside the tolerance below.
  EXPECT_NEAR(f.center.x(), k.c.x(), 6.0 * crlb(0));
  EXPECT_NEAR(f.center.y(), k.c.y(), 6.0 * crlb(1));
  EXPECT_NEAR(f.radius, k.r, 6.0 * crlb(2));
  int arc_inliers = 0;
  for (int i : f.inliers) {
    if (is_outlier[i]) {
      EXPECT_LT(CircleResidual(p[i], k.c, k.r), 0.35) << "outlier " << i << " taken as inlier";
    } else {
      ++arc_inliers;
    }
  }
  EXPECT_EQ(arc_inliers, n_arc);
  EXPECT_NEAR(f.span_deg, 120.0, 0.5);
  EXPECT_LT(f.rms, 1.5 * sigma);
}

struct TableCase {
  bool below;  // arc below its centre (the other sensor z sign)
  int arc_n, table_n;
  double table_gap;  // distance of the table line from the centre, mm, away from the arc
};

class ArcFitTable : public ::testing::TestWithParam<TableCase> {};

TEST_P(ArcFitTable, FindsArcBesideTablePlane) {
  const TableCase& tc = GetParam();
  const Circle k{{10.0, tc.below ? 160.0 : 60.0}, 28.0};
  const double side = tc.below ? -1.0 : 1.0;
  const double table_z = k.c.y() - side * tc.table_gap;
  const double sigma = 0.02;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Points p = SensorProfile(k, 65.0, tc.below, tc.arc_n, tc.table_n, table_z, sigma, seed);
    const ArcFit f = FitArc(p, kR);
    ASSERT_TRUE(f.ok) << f.reason;
    // Points equally spaced in y, noise in z only: the radial noise is sigma sin(angle), at most
    // sigma; bound the error by 6 times the isotropic CRLB of the arc's noise-free points.
    Points arc_truth(p.begin() + tc.table_n / 2, p.begin() + tc.table_n / 2 + tc.arc_n);
    for (Eigen::Vector2d& q : arc_truth) {
      q.y() = k.c.y() + side * std::sqrt(k.r * k.r - std::pow(q.x() - k.c.x(), 2));
    }
    const Eigen::Vector3d crlb = CramerRaoStd(arc_truth, k, sigma);
    EXPECT_NEAR(f.center.x(), k.c.x(), 6.0 * crlb(0));
    EXPECT_NEAR(f.center.y(), k.c.y(), 6.0 * crlb(1));
    EXPECT_NEAR(f.radius, k.r, 6.0 * crlb(2));
    EXPECT_EQ(f.arc_points, tc.arc_n);
    for (int i : f.inliers) {
      EXPECT_GE(i, tc.table_n / 2);
      EXPECT_LT(i, tc.table_n / 2 + tc.arc_n);
    }
    EXPECT_NEAR(f.span_deg, 130.0, 0.5);
  }
}

INSTANTIATE_TEST_SUITE_P(ArcProfiles, ArcFitTable,
                         ::testing::Values(
                             // 40% of 752 points on the table, arc above or below its centre.
                             TableCase{false, 451, 301, 35.0}, TableCase{true, 451, 301, 35.0},
                             // The table holds more points than the arc.
                             TableCase{false, 300, 452, 35.0}, TableCase{true, 250, 502, 45.0},
                             // Table close under the arc ends (sphere on a short stem).
                             TableCase{false, 451, 301, -10.0}));

TEST(ArcFit, FindsSmallArcAmongManyTablePoints) {
  // 40 arc points among 712 on the table: the score subsample holds only ~3 of them.
  const Circle k{{10.0, 60.0}, 28.0};
  const Points p = SensorProfile(k, 65.0, false, 40, 712, 25.0, 0.02, 3);
  const ArcFit f = FitArc(p, kR);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_EQ(f.arc_points, 40);
  EXPECT_NEAR(f.radius, k.r, 0.05);
  EXPECT_NEAR((f.center - k.c).norm(), 0.0, 0.05);
}

TEST(ArcFit, SmallNoisyCircleNearTheSphereEdge) {
  // The plane grazes the sphere: r = 8 mm, 120 points, 0.02 mm depth noise.
  const Circle k{{-4.0, 150.0}, 8.0};
  for (bool below : {false, true}) {
    const Points p =
        SensorProfile(k, 60.0, below, 120, 200, k.c.y() + (below ? 40 : -40), 0.02, 21);
    const ArcFit f = FitArc(p, kR);
    ASSERT_TRUE(f.ok) << f.reason;
    EXPECT_EQ(f.arc_points, 120);
    Points arc_truth(p.begin() + 100, p.begin() + 220);
    const double side = below ? -1.0 : 1.0;
    for (Eigen::Vector2d& q : arc_truth) {
      q.y() = k.c.y() + side * std::sqrt(k.r * k.r - std::pow(q.x() - k.c.x(), 2));
    }
    const Eigen::Vector3d crlb = CramerRaoStd(arc_truth, k, 0.02);
    EXPECT_NEAR(f.center.x(), k.c.x(), 6.0 * crlb(0));
    EXPECT_NEAR(f.center.y(), k.c.y(), 6.0 * crlb(1));
    EXPECT_NEAR(f.radius, k.r, 6.0 * crlb(2));
    EXPECT_NEAR(f.span_deg, 120.0, 0.5);
  }
}

TEST(ArcFit, ResultIsTheGeometricLeastSquaresOptimum) {
  // A noisy short arc, where an algebraic fit differs from the geometric one: at the reported
  // circle the Gauss-Newton step of Σ (‖p − c‖ − r)² over the reported inliers must vanish.
  const Circle k{{0.0, 40.0}, 30.0};
  const Points p = Arc(k, 70.0, 45.0, 200, 0.1, 17);
  const ArcFit f = FitArc(p, kR);
  ASSERT_TRUE(f.ok) << f.reason;
  ASSERT_GE(f.arc_points, 195);  // the 0.3 mm band is 3 sigma here
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  Eigen::Vector3d jte = Eigen::Vector3d::Zero();
  double cost = 0.0;
  for (int i : f.inliers) {
    const Eigen::Vector2d v = p[i] - f.center;
    const double e = v.norm() - f.radius;
    const Eigen::Vector3d j(-v.x() / v.norm(), -v.y() / v.norm(), -1.0);
    jtj += j * j.transpose();
    jte += j * e;
    cost += e * e;
  }
  const Eigen::Vector3d step = jtj.ldlt().solve(-jte);
  const Eigen::Vector3d crlb = CramerRaoStd(Arc(k, 70.0, 45.0, 200), k, 0.1);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(step(i)), 1e-4 * crlb(i)) << i;
  }
  // The last, negligible Gauss-Newton step is taken unevaluated: rms from the model, to ~1e-6.
  EXPECT_NEAR(f.rms, std::sqrt(cost / f.arc_points), 1e-5 * f.rms);
}

TEST(ArcFit, KeepsBothPartsOfAnArcSplitByADropout) {
  // A specular dropout removes 30° from the middle of a 140° arc: both parts are the sphere.
  const Circle k{{0.0, 60.0}, 28.0};
  Points p = Arc(k, 20.0, 55.0, 200);
  const Points right = Arc(k, 105.0, 55.0, 200);
  p.insert(p.end(), right.begin(), right.end());
  const ArcFit f = FitArc(p, kR);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_EQ(f.arc_points, 400);
  EXPECT_NEAR(f.span_deg, 140.0, 1e-6);
  EXPECT_NEAR(f.radius, k.r, 1e-9);
}

TEST(ArcFit, DropsStrayInliersBeyondAGap) {
  // Two stray points lie on the circle's unseen far side (within the inlier band): they are not
  // part of the visible arc and must not stretch its span or pull the fit. In scan order and
  // shuffled (the general path of the angular analysis).
  const Circle k{{5.0, 60.0}, 28.0};
  Points p = Arc(k, 30.0, 120.0, 300, 0.02, 8);
  p.push_back(OnCircle(k, 250.0) + Eigen::Vector2d(0.0, 0.2));
  p.push_back(OnCircle(k, 290.0) - Eigen::Vector2d(0.15, 0.0));
  for (bool shuffle : {false, true}) {
    Points q = p;
    if (shuffle) {
      std::mt19937 rng(1);
      std::shuffle(q.begin(), q.end(), rng);
    }
    const ArcFit f = FitArc(q, kR);
    ASSERT_TRUE(f.ok) << f.reason;
    EXPECT_EQ(f.arc_points, 300);
    EXPECT_NEAR(f.span_deg, 120.0, 0.2);
    for (int i : f.inliers) {
      EXPECT_GT(q[i].y(), 60.0) << "stray point " << i << " kept";
    }
    const Eigen::Vector3d crlb = CramerRaoStd(Arc(k, 30.0, 120.0, 300), k, 0.02);
    EXPECT_NEAR(f.radius, k.r, 5.0 * crlb(2));
  }
  // With the stray filter disabled the far-side points are inliers and the span grows.
  ArcFitOptions o;
  o.max_arc_gap_deg = 360.0;
  const ArcFit f = FitArc(p, kR, o);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_EQ(f.arc_points, 302);
  EXPECT_GT(f.span_deg, 250.0);
}

// ---------------------------------------------------------------------------------------------
// Rejections, each with its reason.

TEST(ArcFit, RejectsShortArcWithReason) {
  const ArcFit f = FitArc(Arc({{0.0, 50.0}, 30.0}, 85.0, 10.0, 100), kR);
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.reason, "arc fit failed: arc spans 10.0 deg (< 20 deg)");
  EXPECT_NEAR(f.span_deg, 10.0, 1e-6);
  ExpectFinite(f);
  // The same arc passes with a lower limit.
  ArcFitOptions o;
  o.min_arc_span_deg = 5.0;
  EXPECT_TRUE(FitArc(Arc({{0.0, 50.0}, 30.0}, 85.0, 10.0, 100), kR, o).ok);
}

TEST(ArcFit, RejectsTooFewPoints) {
  const Circle k{{0.0, 50.0}, 30.0};
  const ArcFit f = FitArc(Arc(k, 30.0, 120.0, 11), kR);
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.reason, "arc fit failed: 11 points (< 12)");
  EXPECT_EQ(f.points, 11);
  EXPECT_TRUE(FitArc(Arc(k, 30.0, 120.0, 12), kR).ok);
}

TEST(ArcFit, RejectsTooFewArcPointsAmongOthers) {
  // 8 points on an arc and 30 scattered points: enough points, too few on any circle.
  Points p = Arc({{0.0, 50.0}, 30.0}, 30.0, 120.0, 8);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  for (int i = 0; i < 30; ++i) {
    p.emplace_back(u(rng), u(rng));
  }
  const ArcFit f = FitArc(p, kR);
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.reason.rfind("arc fit failed: ", 0), 0u) << f.reason;
  ExpectFinite(f);
}

TEST(ArcFit, RejectsEmptyInput) {
  const ArcFit f = FitArc({}, kR);
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.reason, "arc fit failed: 0 points (< 12)");
  EXPECT_EQ(f.points, 0);
  EXPECT_TRUE(f.inliers.empty());
}

TEST(ArcFit, RejectsCircleLargerThanSphere) {
  // r = 36.1 > 1.02 R = 35.445: noise-free (every minimal sample gives r = 36.1) and noisy.
  const Circle k{{0.0, 50.0}, 36.1};
  for (double sigma : {0.0, 0.02}) {
    const ArcFit f = FitArc(Arc(k, 30.0, 120.0, 400, sigma), kR);
    EXPECT_FALSE(f.ok);
    EXPECT_EQ(f.reason.rfind("arc fit failed: r 36.1", 0), 0u) << f.reason;
    EXPECT_NE(f.reason.find("mm > R 34.75 mm"), std::string::npos) << f.reason;
    EXPECT_NEAR(f.radius, 36.1, 0.02);
    if (sigma == 0.0) {
      EXPECT_EQ(f.reason, "arc fit failed: r 36.10 mm > R 34.75 mm");
    }
  }
  // A much larger circle too.
  const ArcFit f = FitArc(Arc({{0.0, 0.0}, 60.0}, 60.0, 60.0, 400), kR);
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.reason, "arc fit failed: r 60.00 mm > R 34.75 mm");
  // The limit follows max_r_over_R.
  ArcFitOptions o;
  o.max_r_over_R = 1.1;
  EXPECT_TRUE(FitArc(Arc(k, 30.0, 120.0, 400), kR, o).ok);
}

TEST(ArcFit, RejectsCollinearAndCoincidentPoints) {
  Points line;
  for (int i = 0; i < 200; ++i) {
    line.emplace_back(-50.0 + 0.5 * i, 3.0 + 0.25 * i);
  }
  ArcFit f = FitArc(line, kR);
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.reason.rfind("arc fit failed: no circle", 0), 0u) << f.reason;
  ExpectFinite(f);

  f = FitArc(Points(100, Eigen::Vector2d(1.0, 2.0)), kR);
  EXPECT_FALSE(f.ok);
  EXPECT_EQ(f.reason.rfind("arc fit failed: ", 0), 0u) << f.reason;
  ExpectFinite(f);

  // A noisy flat line (a profile of the table alone) is no arc either.
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (Eigen::Vector2d& q : line) {
    q.y() += noise(rng);
  }
  f = FitArc(line, kR);
  EXPECT_FALSE(f.ok) << f.radius << " " << f.span_deg;
  ExpectFinite(f);
}

TEST(ArcFit, RejectsBadSphereRadius) {
  const Points p = Arc({{0.0, 50.0}, 30.0}, 30.0, 120.0, 100);
  for (double radius : {0.0, -34.75, std::numeric_limits<double>::quiet_NaN(),
                        std::numeric_limits<double>::infinity()}) {
    const ArcFit f = FitArc(p, radius);
    EXPECT_FALSE(f.ok);
    EXPECT_EQ(f.reason.rfind("arc fit failed: sphere radius", 0), 0u) << f.reason;
  }
}

// ---------------------------------------------------------------------------------------------
// Non-finite points, determinism, garbage.

TEST(ArcFit, SkipsNonFinitePoints) {
  const Circle k{{3.0, 70.0}, 25.0};
  const Points clean = Arc(k, 40.0, 100.0, 200, 0.02);
  Points dirty;
  std::vector<int> index_of_clean;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(clean.size()); ++i) {
    if (i % 7 == 0) {
      dirty.emplace_back(nan, 1.0);  // sensor "no return"
    }
    if (i % 11 == 0) {
      dirty.emplace_back(2.0, -inf);
    }
    index_of_clean.push_back(static_cast<int>(dirty.size()));
    dirty.push_back(clean[i]);
  }
  const ArcFit a = FitArc(clean, kR);
  const ArcFit b = FitArc(dirty, kR);
  ASSERT_TRUE(a.ok) << a.reason;
  ASSERT_TRUE(b.ok) << b.reason;
  EXPECT_EQ(b.points, 200);
  EXPECT_NEAR(b.center.x(), a.center.x(), 1e-9);
  EXPECT_NEAR(b.center.y(), a.center.y(), 1e-9);
  EXPECT_NEAR(b.radius, a.radius, 1e-9);
  ASSERT_EQ(a.inliers.size(), b.inliers.size());
  for (size_t i = 0; i < a.inliers.size(); ++i) {
    EXPECT_EQ(b.inliers[i], index_of_clean[a.inliers[i]]);
  }
  // Only non-finite points: nothing to fit.
  const ArcFit c = FitArc(Points(50, Eigen::Vector2d(nan, nan)), kR);
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.reason, "arc fit failed: 0 points (< 12)");
}

TEST(ArcFit, IsDeterministic) {
  const Circle k{{10.0, 60.0}, 28.0};
  const Points p = SensorProfile(k, 65.0, false, 451, 301, 25.0, 0.05, 9);
  const ArcFit a = FitArc(p, kR), b = FitArc(p, kR);
  ASSERT_TRUE(a.ok) << a.reason;
  EXPECT_EQ(a.center, b.center);  // bit for bit
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_EQ(a.rms, b.rms);
  EXPECT_EQ(a.span_deg, b.span_deg);
  EXPECT_EQ(a.inliers, b.inliers);
  // Another seed draws other samples but finds the same arc.
  ArcFitOptions o;
  o.seed = 12345;
  const ArcFit c = FitArc(p, kR, o);
  ASSERT_TRUE(c.ok) << c.reason;
  EXPECT_NEAR(c.radius, a.radius, 1e-6);
  EXPECT_EQ(c.inliers, a.inliers);
}

TEST(ArcFit, IsThreadSafe) {
  // FitArc keeps per-thread scratch memory: concurrent fits give the serial results.
  std::vector<Points> profiles;
  for (unsigned seed = 1; seed <= 8; ++seed) {
    profiles.push_back(SensorProfile({{10.0, 60.0}, 20.0 + seed}, 65.0, seed % 2 == 0,
                                     300 + 40 * seed, 100 * seed, 20.0, 0.02, seed));
  }
  std::vector<ArcFit> serial;
  serial.reserve(profiles.size());
  for (const Points& p : profiles) {
    serial.push_back(FitArc(p, kR));
  }
  std::vector<std::vector<ArcFit>> parallel(2);
  std::vector<std::thread> threads;
  threads.reserve(2);
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 50; ++rep) {
        for (const Points& p : profiles) {
          parallel[t].push_back(FitArc(p, kR));
        }
      }
    });
  }
  for (std::thread& t : threads) {
    t.join();
  }
  for (int t = 0; t < 2; ++t) {
    ASSERT_EQ(parallel[t].size(), 50 * profiles.size());
    for (size_t i = 0; i < parallel[t].size(); ++i) {
      const ArcFit& a = serial[i % profiles.size()];
      const ArcFit& b = parallel[t][i];
      ASSERT_TRUE(a.ok) << a.reason;
      EXPECT_EQ(a.center, b.center);
      EXPECT_EQ(a.radius, b.radius);
      EXPECT_EQ(a.inliers, b.inliers);
    }
  }
}

TEST(ArcFit, HandlesVeryLongProfiles) {
  // Beyond the cached scratch size (a dense 20000-point scan), then a normal profile again.
  const Circle k{{0.0, 60.0}, 30.0};
  const ArcFit big = FitArc(Arc(k, 30.0, 120.0, 20000, 0.02), kR);
  ASSERT_TRUE(big.ok) << big.reason;
  EXPECT_EQ(big.arc_points, 20000);
  EXPECT_NEAR(big.radius, k.r, 0.002);
  const ArcFit small = FitArc(Arc(k, 30.0, 120.0, 100), kR);
  ASSERT_TRUE(small.ok) << small.reason;
  EXPECT_NEAR(small.radius, k.r, 1e-9);
}

TEST(ArcFit, GarbageNeverCrashesOrReturnsNaN) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> count(0, 800);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = count(rng);
    const double scale = std::pow(10.0, 4.0 * u(rng));  // 1e-4 .. 1e4 mm
    Points p;
    for (int i = 0; i < n; ++i) {
      switch (trial % 4) {
        case 0:  // scattered
          p.emplace_back(scale * u(rng), scale * u(rng));
          break;
        case 1:  // a few distinct values, many duplicates
          p.emplace_back(std::round(3.0 * u(rng)), std::round(3.0 * u(rng)));
          break;
        case 2:  // piecewise lines
          p.emplace_back(i * 0.1, (i % 100) * 0.05 * scale);
          break;
        default:  // an arc with heavy noise
          p.push_back(OnCircle({{0.0, 0.0}, 20.0}, 60.0 + 60.0 * u(rng)) +
                      Eigen::Vector2d(scale * 1e-3 * u(rng), scale * 1e-3 * u(rng)));
      }
    }
    const ArcFit f = FitArc(p, kR);
    ExpectFinite(f);
    EXPECT_EQ(f.ok, f.reason.empty()) << f.reason;
    EXPECT_EQ(f.arc_points, static_cast<int>(f.inliers.size()));
    for (int i : f.inliers) {
      ASSERT_TRUE(i >= 0 && i < n);
    }
    if (f.ok) {
      EXPECT_LE(f.radius, 1.02 * kR);
      EXPECT_GE(f.arc_points, 12);
      EXPECT_GE(f.span_deg, 20.0);
    }
  }
}

TEST(ArcFit, SpanIgnoresPointOrderAndTheSeam) {
  const Circle k{{0.0, 0.0}, 20.0};
  // Arc across the ±180° seam, shuffled.
  Points p = Arc(k, 150.0, 70.0, 300);
  std::mt19937 rng(4);
  std::shuffle(p.begin(), p.end(), rng);
  const ArcFit f = FitArc(p, kR);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_NEAR(f.span_deg, 70.0, 1e-6);
  EXPECT_NEAR(f.radius, 20.0, 1e-9);
}

}  // namespace
}  // namespace spherecal
