// Profile -> arc (METHOD.md section 2, paper eq. 4).
//
// Pipeline, for one profile of n finite points (centred on their mean for conditioning):
//  1. Consensus (MSAC): minimal samples of 3 points give circles; each is scored on a fixed
//     subsample of at most kScoreSubsample points with the truncated quadratic loss
//     Σ min(e², t²), e the radial residual, t = inlier_threshold_mm. The iteration count adapts
//     to the best inlier ratio seen. Hypotheses with r outside [min_r_over_R, max_r_over_R] · R
//     are discarded.
//  2. The best hypothesis selects its inliers among all n points (|e| < t). Taubin's algebraic
//     fit on them starts a Levenberg–Marquardt fit of (cx, cy, r) minimising Σ (‖p − c‖ − r)²;
//     the inliers are re-selected with the refined circle, and the two fits repeated while they
//     change (at most kMaxReselections times).
//  3. Angular analysis of the inliers around the centre: the span (360° minus the largest gap
//     between angularly consecutive inliers, in O(n) without sorting) and stray inliers cut off
//     from the arc by a wide gap, which are dropped before a last geometric fit.
//  4. Acceptance: enough inliers, enough span, r within the limits. On failure, further
//     attempts (scoring on all points, removing non-arc structures such as a table line) before
//     giving up with the first attempt's reason.
//
// Speed (a 752-point profile in ~10 µs): per-point loops run on flat arrays from a per-thread
// scratch, allocation free; the consensus and the inlier tests need no square root
// ((r − t)² < d² < (r + t)²); Taubin's start lets the geometric fit converge in about one pass
// over the points; the geometric pass and the angle computation have SSE2 forms; ordered
// profiles take a fast path in the angular analysis.
#include "core/arc_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>

#include <Eigen/Dense>

// The two hot loops have SSE2 forms (every x86-64 CPU has SSE2); elsewhere, or with
// SPHERECAL_ARC_FIT_SCALAR defined, plain scalar code runs.
#if defined(__SSE2__) && !defined(SPHERECAL_ARC_FIT_SCALAR)
#include <emmintrin.h>
#define SPHERECAL_ARC_FIT_SSE2 1
#else
#define SPHERECAL_ARC_FIT_SSE2 0
#endif

namespace spherecal {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

// Hypotheses are scored on at most this many points, spread evenly over the profile.
constexpr int kScoreSubsample = 64;
// Consensus stops once an all-inlier sample has been drawn with this probability.
constexpr double kConfidence = 0.999;
// Fewest consensus iterations (unless options.ransac_iterations is smaller).
constexpr int kMinIterations = 12;
// Times the inliers are re-selected after a geometric refinement.
constexpr int kMaxReselections = 2;
// Levenberg–Marquardt limits.
constexpr int kMaxLmIterations = 50;
// When no acceptable arc is found, a second consensus admits circles up to this factor times the
// largest accepted radius, to report "r > R" rather than a vaguer reason.
constexpr double kDiagnosticRadiusFactor = 4.0;
// When no acceptable arc is found, structures (lines, short arcs) are removed and the search
// repeated at most this many times.
constexpr int kMaxRemovedStructures = 3;

struct Circle {
  double cx = 0.0;
  double cy = 0.0;
  double r = 0.0;
};

bool IsFinite(const Circle& c) {
  return std::isfinite(c.cx) && std::isfinite(c.cy) && std::isfinite(c.r);
}

// SplitMix64: small, fast and identical on every platform (std distributions are not).
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform integer in [0, n), n >= 1 (Lemire's multiply-shift; bias < n / 2^32, negligible).
  int Below(int n) { return static_cast<int>(((Next() >> 32) * static_cast<uint64_t>(n)) >> 32); }

 private:
  uint64_t state_;
};

// Circle through the points a, b, c. Relative to a, the centre p satisfies u·p = |u|²/2 and
// v·p = |v|²/2 with u = b − a, v = c − a (it is as far from b and from c as from a), a 2×2 linear
// system solved by Cramer's rule. Returns false for (nearly) collinear or coincident points.
bool CircleFrom3(double ax, double ay, double bx, double by, double cx, double cy, Circle* out) {
  const double ux = bx - ax, uy = by - ay;
  const double vx = cx - ax, vy = cy - ay;
  const double det = ux * vy - uy * vx;  // 2 × signed triangle area
  const double uu = ux * ux + uy * uy;
  const double vv = vx * vx + vy * vy;
  // |det| = |u||v| sin(angle): reject when the three points are within ~1e-9 rad of a line.
  if (!(std::abs(det) > 1e-9 * std::sqrt(uu * vv))) {
    return false;
  }
  const double inv = 0.5 / det;
  const double px = (uu * vy - vv * uy) * inv;
  const double py = (vv * ux - uu * vx) * inv;
  out->cx = ax + px;
  out->cy = ay + py;
  out->r = std::sqrt(px * px + py * py);
  return true;
}

// Inlier band of a circle without square roots: |‖p − c‖ − r| < t  <=>  lo < d² < hi.
struct Band {
  double lo, hi;
};
Band InlierBand(const Circle& c, double t) {
  const double lo = c.r > t ? (c.r - t) * (c.r - t) : -1.0;
  return {lo, (c.r + t) * (c.r + t)};
}

// A subset of the points: their indices (into the finite points) and coordinates, contiguous so
// the refinement loops stream memory.
struct Selection {
  int* index = nullptr;
  double* x = nullptr;
  double* y = nullptr;
  int count = 0;
  double sum_x = 0.0;  // Σx, Σy of the selected points
  double sum_y = 0.0;
};

// Selects the n points (x, y) within t of circle c into *out.
void SelectInliers(const double* x, const double* y, int n, const Circle& c, double t,
                   Selection* out) {
  const Band band = InlierBand(c, t);
  int* const index = out->index;
  double* const sx = out->x;
  double* const sy = out->y;
  int m = 0;
  double sum_x = 0.0, sum_y = 0.0;
  for (int i = 0; i < n; ++i) {
    const double dx = x[i] - c.cx, dy = y[i] - c.cy;
    const double d2 = dx * dx + dy * dy;
    // Branch-free compaction: always write, advance only for an inlier.
    const int in = (d2 > band.lo) & (d2 < band.hi);
    index[m] = i;
    sx[m] = x[i];
    sy[m] = y[i];
    sum_x += in ? x[i] : 0.0;
    sum_y += in ? y[i] : 0.0;
    m += in;
  }
  out->count = m;
  out->sum_x = sum_x;
  out->sum_y = sum_y;
}

bool SameIndices(const Selection& a, const Selection& b) {
  return a.count == b.count && std::memcmp(a.index, b.index, sizeof(int) * a.count) == 0;
}

// Taubin's algebraic circle fit (Taubin 1991), solved as in Chernov's "CircleFitByTaubin",
// for m points with centroid (mx, my):
// with centred data (X, Y), Z = X² + Y² and the moments M.., the fit is the smallest root η of the
// cubic characteristic polynomial P(η) = det(M − η N) (N Taubin's constraint matrix), found by
// Newton's method from η = 0, which converges monotonically to it. The centre then solves
//   [Mxx − η, Mxy; Mxy, Myy − η] (a, b)ᵀ = (Mxz, Myz)ᵀ / 2,   r² = a² + b² + Mz.
// Nearly unbiased on short arcs, unlike Kåsa's fit, and a good start for the geometric fit.
bool TaubinFit(const double* x, const double* y, int m, double mx, double my, Circle* out) {
  if (m < 3) {
    return false;
  }
  double sxx = 0.0, syy = 0.0, sxy = 0.0, sxz = 0.0, syz = 0.0, szz = 0.0;
  for (int i = 0; i < m; ++i) {
    const double xi = x[i] - mx, yi = y[i] - my;
    const double zi = xi * xi + yi * yi;
    sxy += xi * yi;
    sxx += xi * xi;
    syy += yi * yi;
    sxz += xi * zi;
    syz += yi * zi;
    szz += zi * zi;
  }
  const double inv_m = 1.0 / m;
  const double Mxx = sxx * inv_m, Myy = syy * inv_m, Mxy = sxy * inv_m;
  const double Mxz = sxz * inv_m, Myz = syz * inv_m, Mzz = szz * inv_m;
  const double Mz = Mxx + Myy;
  const double cov_xy = Mxx * Myy - Mxy * Mxy;
  const double var_z = Mzz - Mz * Mz;
  // P(η) = A3 η³ + A2 η² + A1 η + A0.
  const double A3 = 4.0 * Mz;
  const double A2 = -3.0 * Mz * Mz - Mzz;
  const double A1 = var_z * Mz + 4.0 * cov_xy * Mz - Mxz * Mxz - Myz * Myz;
  const double A0 = Mxz * (Mxz * Myy - Myz * Mxy) + Myz * (Myz * Mxx - Mxz * Mxy) - var_z * cov_xy;
  const double A22 = A2 + A2, A33 = A3 + A3 + A3;
  double eta = 0.0, p = A0;
  for (int it = 0; it < 99; ++it) {
    const double dp = A1 + eta * (A22 + A33 * eta);
    const double eta_new = eta - p / dp;
    if (!std::isfinite(eta_new) || eta_new == eta) {
      break;
    }
    const double p_new = A0 + eta_new * (A1 + eta_new * (A2 + eta_new * A3));
    if (std::abs(p_new) >= std::abs(p)) {
      break;
    }
    eta = eta_new;
    p = p_new;
  }
  const double det = eta * eta - eta * Mz + cov_xy;
  if (!(std::abs(det) > 0.0)) {
    return false;
  }
  const double a = (Mxz * (Myy - eta) - Myz * Mxy) / (2.0 * det);
  const double b = (Myz * (Mxx - eta) - Mxz * Mxy) / (2.0 * det);
  Circle c{a + mx, b + my, std::sqrt(a * a + b * b + Mz)};
  if (!IsFinite(c)) {
    return false;
  }
  *out = c;
  return true;
}

// Normal equations of the geometric fit at circle c over m points. Residual of point i:
// e_i = d_i − r with d_i = ‖p_i − c‖; its gradient with respect to (cx, cy, r) is
// J_i = (−u_x, −u_y, −1), u = (p_i − c) / d_i the unit radial direction.
struct NormalEquations {
  Eigen::Matrix3d jtj;
  Eigen::Vector3d jte;
  double cost;  // Σ e_i²
};

void Accumulate(const double* x, const double* y, int m, const Circle& c, NormalEquations* ne) {
  // Sums Σu_x², Σu_x u_y, Σu_y², Σu_x, Σu_y, Σu_x e, Σu_y e, Σe, Σe². A point exactly at the
  // centre has no radial direction: u = 0 there (it still counts in r).
  double sum[9] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  int i = 0;
#if SPHERECAL_ARC_FIT_SSE2
  // Two points at a time: the square root and the division dominate, and their packed forms
  // cost about as much as one scalar operation.
  {
    const __m128d cx = _mm_set1_pd(c.cx), cy = _mm_set1_pd(c.cy), r = _mm_set1_pd(c.r);
    const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0);
    __m128d acc[9];
    for (__m128d& v : acc) {
      v = zero;
    }
    for (; i + 2 <= m; i += 2) {
      const __m128d dx = _mm_sub_pd(_mm_loadu_pd(x + i), cx);
      const __m128d dy = _mm_sub_pd(_mm_loadu_pd(y + i), cy);
      const __m128d d = _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)));
      const __m128d inv = _mm_and_pd(_mm_cmpgt_pd(d, zero), _mm_div_pd(one, d));
      const __m128d ux = _mm_mul_pd(dx, inv), uy = _mm_mul_pd(dy, inv);
      const __m128d e = _mm_sub_pd(d, r);
      acc[0] = _mm_add_pd(acc[0], _mm_mul_pd(ux, ux));
      acc[1] = _mm_add_pd(acc[1], _mm_mul_pd(ux, uy));
      acc[2] = _mm_add_pd(acc[2], _mm_mul_pd(uy, uy));
      acc[3] = _mm_add_pd(acc[3], ux);
      acc[4] = _mm_add_pd(acc[4], uy);
      acc[5] = _mm_add_pd(acc[5], _mm_mul_pd(ux, e));
      acc[6] = _mm_add_pd(acc[6], _mm_mul_pd(uy, e));
      acc[7] = _mm_add_pd(acc[7], e);
      acc[8] = _mm_add_pd(acc[8], _mm_mul_pd(e, e));
    }
    for (int k = 0; k < 9; ++k) {
      double lanes[2];
      _mm_storeu_pd(lanes, acc[k]);
      sum[k] = lanes[0] + lanes[1];
    }
  }
#endif
  for (; i < m; ++i) {
    const double dx = x[i] - c.cx, dy = y[i] - c.cy;
    const double d = std::sqrt(dx * dx + dy * dy);
    const double inv = d > 0.0 ? 1.0 / d : 0.0;
    const double ux = dx * inv, uy = dy * inv;
    const double e = d - c.r;
    sum[0] += ux * ux;
    sum[1] += ux * uy;
    sum[2] += uy * uy;
    sum[3] += ux;
    sum[4] += uy;
    sum[5] += ux * e;
    sum[6] += uy * e;
    sum[7] += e;
    sum[8] += e * e;
  }
  ne->jtj << sum[0], sum[1], sum[3], sum[1], sum[2], sum[4], sum[3], sum[4], static_cast<double>(m);
  ne->jte << -sum[5], -sum[6], -sum[7];
  ne->cost = sum[8];
}

// Levenberg–Marquardt (Marquardt's diagonal scaling) on the geometric circle fit over m points,
// starting at *c. On return *c is the best circle found and *cost its Σ e². Each iteration costs
// one pass over the points: the normal equations at a candidate are computed together with its
// cost and reused when the candidate is accepted.
void RefineGeometric(const double* x, const double* y, int m, Circle* c, double* cost) {
  NormalEquations cur, cand;
  Accumulate(x, y, m, *c, &cur);
  double lambda = 1e-6;
  for (int it = 0; it < kMaxLmIterations; ++it) {
    Eigen::Matrix3d a = cur.jtj;
    a.diagonal() *= 1.0 + lambda;
    // Solve (JᵀJ + λ diag JᵀJ) δ = −Jᵀe.
    const Eigen::Vector3d delta = a.ldlt().solve(-cur.jte);
    if (!delta.allFinite()) {
      break;
    }
    // Gain predicted by the quadratic model: −(δᵀJᵀe + ½ δᵀJᵀJδ).
    const double predicted = -(delta.dot(cur.jte) + 0.5 * delta.dot(cur.jtj * delta));
    const double step = delta.norm();
    if (step <= 1e-12 * (1.0 + c->r)) {
      break;  // converged to rounding level
    }
    const Circle next{c->cx + delta(0), c->cy + delta(1), c->r + delta(2)};
    // A step that is small compared with the fit's own uncertainty is taken without evaluating
    // it (saving a pass over the points) and ends the iteration: the Gauss–Newton model is
    // accurate there, and what is left is far below the noise. Size in units of the fit's standard
    // deviation (Mahalanobis, covariance σ² (JᵀJ)⁻¹ with σ² ≈ cost / m, λ negligible):
    // sqrt(δᵀJᵀJδ / σ²) ≈ sqrt(2 · predicted · m / cost); the limit is 0.1, i.e.
    // predicted < 0.005 · cost / m. The cost is then taken from the model.
    if (!(predicted > 5e-3 * cur.cost / m)) {
      if (predicted > 0.0) {
        *c = next;
        cur.cost = std::max(0.0, cur.cost - predicted);
      }
      break;
    }
    Accumulate(x, y, m, next, &cand);
    if (std::isfinite(cand.cost) && cand.cost < cur.cost) {
      *c = next;
      cur = cand;
      lambda = std::max(lambda * 0.1, 1e-12);
    } else {
      lambda *= 10.0;
      if (lambda > 1e8) {
        break;
      }
    }
  }
  *cost = cur.cost;
}

// Angles of the points (x, y) around (cx, cy) in [0, 2π], to |error| < 1e-5 rad: atan on [0, 1]
// by Abramowitz & Stegun 4.4.47 and octant symmetry. Branch-free, so the compiler can vectorise
// it. Only for bucketing and gaps; reported angles use std::atan2.
void Angles(const double* x, const double* y, int m, double cx, double cy, double* angle) {
  constexpr double c1 = 0.9998660, c3 = -0.3302995, c5 = 0.1801410, c7 = -0.0851330, c9 = 0.0208351;
  constexpr double kTiny = 1e-300;  // 0 / (0 + tiny) = 0 for a point at the centre
  int i = 0;
#if SPHERECAL_ARC_FIT_SSE2
  {
    const __m128d vcx = _mm_set1_pd(cx), vcy = _mm_set1_pd(cy), zero = _mm_setzero_pd();
    const __m128d sign = _mm_set1_pd(-0.0), tiny = _mm_set1_pd(kTiny);
    const __m128d half_pi = _mm_set1_pd(0.5 * kPi), pi = _mm_set1_pd(kPi);
    const __m128d two_pi = _mm_set1_pd(kTwoPi);
    // mask ? a : b
    auto select = [](__m128d mask, __m128d a, __m128d b) {
      return _mm_or_pd(_mm_and_pd(mask, a), _mm_andnot_pd(mask, b));
    };
    for (; i + 2 <= m; i += 2) {
      const __m128d dx = _mm_sub_pd(_mm_loadu_pd(x + i), vcx);
      const __m128d dy = _mm_sub_pd(_mm_loadu_pd(y + i), vcy);
      const __m128d ax = _mm_andnot_pd(sign, dx), ay = _mm_andnot_pd(sign, dy);
      const __m128d a = _mm_div_pd(_mm_min_pd(ax, ay), _mm_add_pd(_mm_max_pd(ax, ay), tiny));
      const __m128d s = _mm_mul_pd(a, a);
      __m128d p = _mm_add_pd(_mm_mul_pd(s, _mm_set1_pd(c9)), _mm_set1_pd(c7));
      p = _mm_add_pd(_mm_mul_pd(s, p), _mm_set1_pd(c5));
      p = _mm_add_pd(_mm_mul_pd(s, p), _mm_set1_pd(c3));
      p = _mm_add_pd(_mm_mul_pd(s, p), _mm_set1_pd(c1));
      p = _mm_mul_pd(a, p);
      p = select(_mm_cmpgt_pd(ay, ax), _mm_sub_pd(half_pi, p), p);
      p = select(_mm_cmplt_pd(dx, zero), _mm_sub_pd(pi, p), p);
      p = select(_mm_cmplt_pd(dy, zero), _mm_sub_pd(two_pi, p), p);
      _mm_storeu_pd(angle + i, p);
    }
  }
#endif
  for (; i < m; ++i) {
    const double dx = x[i] - cx, dy = y[i] - cy;
    const double ax = std::abs(dx), ay = std::abs(dy);
    const double a = std::min(ax, ay) / (std::max(ax, ay) + kTiny);
    const double s = a * a;
    double p = a * (c1 + s * (c3 + s * (c5 + s * (c7 + s * c9))));
    p = ay > ax ? 0.5 * kPi - p : p;
    p = dx < 0.0 ? kPi - p : p;
    angle[i] = dy < 0.0 ? kTwoPi - p : p;
  }
}

// Scratch of the angular analysis (per bucket, except bucket_of: per point).
struct AngleScratch {
  double* bmin = nullptr;  // per bucket: smallest angle in it
  double* bmax = nullptr;  // largest angle
  int* imin = nullptr;     // the points holding them
  int* imax = nullptr;
  int* count = nullptr;          // points in the bucket; later its cluster, then its keep flag
  int* occupied = nullptr;       // occupied buckets in angular order
  int* cluster_count = nullptr;  // points per cluster
  int* bucket_of = nullptr;      // per point: its bucket
  double* angle = nullptr;       // per point: its angle
};

struct ArcExtent {
  double span_deg = 0.0;  // angle covered by the kept points
  int kept = 0;           // points with keep[i] = 1
};

// Buckets for m points whose gaps above max_gap_rad must be seen exactly (see AnalyseArc).
int BucketCount(int m, double max_gap_rad) {
  return std::max(m, static_cast<int>(std::ceil(kTwoPi / max_gap_rad)) + 1);
}

// Fewest points of a kept cluster, given the largest cluster's size (see AnalyseArc).
int MinKeptCluster(int biggest) { return std::max(std::min(3, biggest), (biggest + 9) / 10); }

// Exact angle from vector a to vector b, counter-clockwise if ccw, else clockwise, in [0, 2π).
double OrientedAngle(double ax, double ay, double bx, double by, bool ccw) {
  const double cross = ax * by - ay * bx;
  double angle = std::atan2(ccw ? cross : -cross, ax * bx + ay * by);
  if (angle < 0.0) {
    angle += kTwoPi;
  }
  return angle;
}

// AnalyseArc's fast path for points already in angular order: a sensor scans the profile in
// order and the arc's inliers keep it. Consecutive points are then joined by steps of one sign
// (cross product v_i × v_i+1), and everything follows from cross and dot products, without any
// angle: a step exceeds G < 90° iff |v_i × v_i+1| > (v_i · v_i+1) tan G. Requires every step
// below 90° (positive dot product) and every point within 180° of the first (v_0 × v_i of the
// steps' sign; with steps < 90° the sequence cannot wind past 360° unseen); otherwise returns
// false and the general path runs. `cluster` is scratch, one int a point.
bool AnalyseOrderedArc(const double* x, const double* y, int m, double cx, double cy,
                       double max_gap_rad, int* cluster, int* cluster_count, int* keep,
                       ArcExtent* out) {
  if (m < 3) {
    return false;
  }
  const double x0 = x[0] - cx, y0 = y[0] - cy;
  const double xl = x[m - 1] - cx, yl = y[m - 1] - cy;
  const double first_last = x0 * yl - y0 * xl;
  if (first_last == 0.0) {
    return false;
  }
  const bool ccw = first_last > 0.0;
  const double sign = ccw ? 1.0 : -1.0;
  // Total angle and the split threshold G = max(max_gap, 3 × mean spacing) of AnalyseArc.
  const double total = OrientedAngle(x0, y0, xl, yl, ccw);
  if (total >= kPi) {
    return false;
  }
  const double split = std::max(max_gap_rad, 3.0 * total / (m - 1));
  // Every step is below 90°: a split of 90° or more cannot occur.
  const double tan_split =
      split < 0.5 * kPi ? std::tan(split) : std::numeric_limits<double>::infinity();
  int clusters = 0;
  cluster_count[0] = 1;
  cluster[0] = 0;
  double px = x0, py = y0;
  for (int i = 1; i < m; ++i) {
    const double vx = x[i] - cx, vy = y[i] - cy;
    const double step_cross = sign * (px * vy - py * vx);
    const double step_dot = px * vx + py * vy;
    const double from_first = sign * (x0 * vy - y0 * vx);
    if (!(step_cross > 0.0 && step_dot > 0.0 && from_first > 0.0)) {
      return false;
    }
    if (step_cross > step_dot * tan_split) {
      cluster_count[++clusters] = 0;
    }
    ++cluster_count[clusters];
    cluster[i] = clusters;
    px = vx;
    py = vy;
  }
  const int min_kept =
      MinKeptCluster(*std::max_element(cluster_count, cluster_count + clusters + 1));
  int first = -1, last = -1;
  out->kept = 0;
  for (int i = 0; i < m; ++i) {
    keep[i] = cluster_count[cluster[i]] >= min_kept;
    if (keep[i]) {
      if (first < 0) {
        first = i;
      }
      last = i;
      ++out->kept;
    }
  }
  out->span_deg =
      (180.0 / kPi) * OrientedAngle(x[first] - cx, y[first] - cy, x[last] - cx, y[last] - cy, ccw);
  return true;
}

// Angular analysis of m points around centre (cx, cy), in O(m) without sorting.
//
// Span: 360° minus the largest gap between angularly consecutive points. The largest of m gaps
// summing to 360° is at least 360°/m, so with B >= m equal buckets it never lies inside a bucket:
// it is the largest difference between the maximum angle of an occupied bucket and the minimum of
// the next occupied one, circularly (the pigeonhole maximum-gap algorithm). The end points of the
// covered range then give the span with one exact atan2.
//
// Strays: the visible arc is one piece, perhaps with dropouts. Walking the occupied buckets from
// the largest gap on, gaps wider than G = max(max_gap_rad, 3 × mean point spacing) split the
// points into clusters (bucket width <= max_gap_rad, so such gaps are between buckets). Clusters
// with fewer than max(3, 10% of the largest cluster's) points are dropped (keep[i] = 0): they are
// stray points that happen to lie near the circle, often on its unseen far side, where their
// leverage on the fit is large. Bigger clusters (an arc cut by a dropout) are kept.
ArcExtent AnalyseArc(const double* x, const double* y, int m, double cx, double cy,
                     double max_gap_rad, AngleScratch* s, int* keep) {
  ArcExtent out;
  if (m <= 0) {
    return out;
  }
  if (AnalyseOrderedArc(x, y, m, cx, cy, max_gap_rad, s->bucket_of, s->cluster_count, keep, &out)) {
    return out;
  }
  const int buckets = BucketCount(m, max_gap_rad);
  const double inf = std::numeric_limits<double>::infinity();
  std::fill(s->bmin, s->bmin + buckets, inf);
  std::fill(s->bmax, s->bmax + buckets, -inf);
  std::fill(s->count, s->count + buckets, 0);
  const double to_bucket = buckets / kTwoPi;
  Angles(x, y, m, cx, cy, s->angle);
  for (int i = 0; i < m; ++i) {
    const double t = s->angle[i];
    const int b = std::min(buckets - 1, std::max(0, static_cast<int>(t * to_bucket)));
    s->bucket_of[i] = b;
    ++s->count[b];
    if (t < s->bmin[b]) {
      s->bmin[b] = t;
      s->imin[b] = i;
    }
    if (t > s->bmax[b]) {
      s->bmax[b] = t;
      s->imax[b] = i;
    }
  }
  int k_occ = 0;
  for (int b = 0; b < buckets; ++b) {
    if (s->count[b] > 0) {
      s->occupied[k_occ++] = b;
    }
  }
  // Gap after occupied bucket k (to the next one, circularly).
  auto gap_after = [&](int k) {
    const int b = s->occupied[k];
    const int next = s->occupied[k + 1 < k_occ ? k + 1 : 0];
    return s->bmin[next] - s->bmax[b] + (k + 1 < k_occ ? 0.0 : kTwoPi);
  };
  int largest = 0;
  double largest_gap = -1.0;
  for (int k = 0; k < k_occ; ++k) {
    const double g = gap_after(k);
    if (g > largest_gap) {
      largest_gap = g;
      largest = k;
    }
  }
  const double mean_spacing = m > 1 ? (kTwoPi - largest_gap) / (m - 1) : 0.0;
  const double split = std::max(max_gap_rad, 3.0 * mean_spacing);
  // Walk from the bucket after the largest gap; occupied[] is rotated into walk order in place.
  std::rotate(s->occupied, s->occupied + (largest + 1) % k_occ, s->occupied + k_occ);
  int clusters = 0;
  s->cluster_count[0] = 0;
  for (int k = 0; k < k_occ; ++k) {
    const int b = s->occupied[k];
    if (k > 0) {
      const int prev = s->occupied[k - 1];
      double g = s->bmin[b] - s->bmax[prev];
      if (g < 0.0) {
        g += kTwoPi;
      }
      if (g > split) {
        s->cluster_count[++clusters] = 0;
      }
    }
    s->cluster_count[clusters] += s->count[b];
    s->count[b] = clusters;  // from here on: the bucket's cluster
  }
  const int biggest = *std::max_element(s->cluster_count, s->cluster_count + clusters + 1);
  const int min_kept = MinKeptCluster(biggest);
  int first = -1, last = -1;  // walk positions of the first and last kept buckets
  for (int k = 0; k < k_occ; ++k) {
    const int b = s->occupied[k];
    const bool kept = s->cluster_count[s->count[b]] >= min_kept;
    s->count[b] = kept ? 1 : 0;  // from here on: the bucket's keep flag
    if (kept) {
      if (first < 0) {
        first = k;
      }
      last = k;
    }
  }
  for (int i = 0; i < m; ++i) {
    keep[i] = s->count[s->bucket_of[i]];
    out.kept += keep[i];
  }
  // The kept points cover the arc from the first kept point counter-clockwise to the last.
  const int i0 = s->imin[s->occupied[first]], i1 = s->imax[s->occupied[last]];
  out.span_deg =
      (180.0 / kPi) * OrientedAngle(x[i0] - cx, y[i0] - cy, x[i1] - cx, y[i1] - cy, true);
  return out;
}

__attribute__((format(printf, 1, 2))) std::string Format(const char* fmt, ...) {
  char buf[200];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  return buf;
}

void Fail(ArcFit* fit, const std::string& why) {
  fit->ok = false;
  fit->reason = "arc fit failed: " + why;
}

// Data and scratch of one FitArc call.
struct Workspace {
  int n = 0;                  // finite points
  const double* x = nullptr;  // their centred coordinates, n each
  const double* y = nullptr;
  Selection cur;                    // current inliers
  Selection other;                  // candidate inliers (swapped with cur)
  AngleScratch angles;              // span and stray analysis
  int* keep = nullptr;              // per inlier
  int m = 0;                        // points hypotheses are scored on
  const double* score_x = nullptr;  // them: a subsample, or all points
  const double* score_y = nullptr;
  double sub_x[kScoreSubsample];  // the subsample
  double sub_y[kScoreSubsample];
};

// Step 1, consensus (MSAC) on the points w.x, w.y, scored on w.score_x, w.score_y. Returns false if
// no sample gave a circle with r in [r_min, r_max].
bool Consensus(const Workspace& w, double t, double r_min, double r_max,
               const ArcFitOptions& options, Circle* best) {
  const int n = w.n, m = w.m;
  const double* x = w.x;
  const double* y = w.y;
  // Half of the samples are local: profiles are usually ordered along the sensor's scan line, so
  // three points close in index most likely lie on the same structure (NAPSAC-like); this finds
  // arcs holding a minority of the points. Local windows alternate between n/8 and n/32 points
  // either side (large and small arcs). The other half is uniform, which needs no order.
  const int wide_window = std::max(8, n / 8), narrow_window = std::max(8, n / 32);
  Rng rng(0x5EED5EEDull ^ (static_cast<uint64_t>(options.seed) * 0x9E3779B97F4A7C15ull));
  const double t2 = t * t;
  const double log_fail = std::log(1.0 - kConfidence);
  int max_iterations = options.ransac_iterations;
  const int min_iterations = std::min(kMinIterations, max_iterations);
  double best_score = std::numeric_limits<double>::infinity();
  bool found = false;
  for (int it = 0; it < max_iterations; ++it) {
    const int i = rng.Below(n);
    int j, k;
    if ((it & 1) == 0) {
      j = rng.Below(n);
      k = rng.Below(n);
    } else {
      const int window = (it & 2) ? narrow_window : wide_window;
      const int lo = std::max(0, i - window), hi = std::min(n - 1, i + window);
      j = lo + rng.Below(hi - lo + 1);
      k = lo + rng.Below(hi - lo + 1);
    }
    if (i == j || j == k || i == k) {
      continue;
    }
    Circle h;
    if (!CircleFrom3(x[i], y[i], x[j], y[j], x[k], y[k], &h)) {
      continue;
    }
    if (h.r > r_max || h.r < r_min) {
      continue;
    }
    // Truncated quadratic loss; near the circle e = (d² − r²) / (d + r) ≈ (d² − r²) / (2r),
    // exact to a relative t / r for |e| < t ≪ r, plenty for ranking hypotheses.
    const double inv_2r = 0.5 / h.r, r2 = h.r * h.r;
    double score = 0.0;
    int count = 0;
    for (int s = 0; s < m; ++s) {
      const double dx = w.score_x[s] - h.cx, dy = w.score_y[s] - h.cy;
      const double e = (dx * dx + dy * dy - r2) * inv_2r;
      const double e2 = e * e;
      count += e2 < t2;
      score += std::min(e2, t2);
    }
    if (score < best_score) {
      best_score = score;
      *best = h;
      found = true;
      // Adaptive stopping: with inlier ratio q, N = log(1 − p) / log(1 − q³) samples contain an
      // all-inlier one with probability p.
      const double q = static_cast<double>(count) / m;
      const double q3 = q * q * q;
      int needed = max_iterations;
      if (q3 >= 1.0) {
        needed = 0;
      } else if (q3 > 0.0) {
        const double nd = std::ceil(log_fail / std::log1p(-q3));
        if (nd < max_iterations) {
          needed = static_cast<int>(nd);
        }
      }
      max_iterations =
          std::min(options.ransac_iterations, std::max(min_iterations, std::max(needed, it + 1)));
    }
  }
  return found;
}

// Covariance of the circle (cx, cy, r) fitted to the m points: sigma^2 (J^T J)^-1 at c with
// sigma^2 = rms^2 m / (m - 3), rms floored at 1e-6 mm; 100 I when singular.
Eigen::Matrix3d CircleCovariance(const double* x, const double* y, int m, const Circle& c,
                                 double rms) {
  NormalEquations ne;
  Accumulate(x, y, m, c, &ne);
  const double floored = std::max(rms, 1e-6);
  const double sigma2 = floored * floored * m / std::max(1, m - 3);
  Eigen::Matrix3d cov = ne.jtj.ldlt().solve(Eigen::Matrix3d::Identity()) * sigma2;
  if (!cov.allFinite()) cov = Eigen::Matrix3d::Identity() * 1e2;
  return cov;
}

struct Refined {
  Circle c;
  double cost = 0.0;  // Σ e² over the inliers, w.cur
};

// Sum of squared geometric residuals of the selection against c.
double Cost(const Selection& s, const Circle& c) {
  NormalEquations ne;
  Accumulate(s.x, s.y, s.count, c, &ne);
  return ne.cost;
}

// Step 2: algebraic then geometric fit on the consensus set, with inlier re-selection. The final
// inliers are left in w->cur.
Refined Refine(Workspace* w, double t, const Circle& start) {
  Circle c = start;
  SelectInliers(w->x, w->y, w->n, c, t, &w->cur);
  double cost = 0.0;
  bool cost_valid = false;
  for (int round = 0; round <= kMaxReselections && w->cur.count >= 3; ++round) {
    // Taubin's fit on the current inliers starts the geometric fit within a small fraction of
    // the noise of its optimum, so that a single pass usually suffices; it is skipped if far
    // from the current circle (a degenerate inlier set).
    const Selection& in = w->cur;
    Circle taubin;
    if (TaubinFit(in.x, in.y, in.count, in.sum_x / in.count, in.sum_y / in.count, &taubin) &&
        std::hypot(taubin.cx - c.cx, taubin.cy - c.cy) < 0.5 * c.r &&
        std::abs(taubin.r - c.r) < 0.5 * c.r) {
      c = taubin;
    }
    RefineGeometric(in.x, in.y, in.count, &c, &cost);
    SelectInliers(w->x, w->y, w->n, c, t, &w->other);
    cost_valid = SameIndices(w->cur, w->other);
    std::swap(w->cur, w->other);
    if (cost_valid) {
      break;
    }
  }
  if (!cost_valid) {
    cost = Cost(w->cur, c);
  }
  return {c, cost};
}

// Uninitialised scratch arrays that only grow. One per thread is kept between calls: FitArc
// runs once per profile, often thousands of times in a row, and fresh memory costs more than
// the fit's arithmetic (page faults, cache misses).
class Scratch {
 public:
  double* Doubles(size_t n) {
    if (n > doubles_size_) {
      doubles_.reset(new double[n]);
      doubles_size_ = n;
    }
    return doubles_.get();
  }
  int* Ints(size_t n) {
    if (n > ints_size_) {
      ints_.reset(new int[n]);
      ints_size_ = n;
    }
    return ints_.get();
  }

 private:
  std::unique_ptr<double[]> doubles_;
  std::unique_ptr<int[]> ints_;
  size_t doubles_size_ = 0;
  size_t ints_size_ = 0;
};

// Larger profiles (in doubles of scratch; 752 points need ~6800) get memory of their own.
constexpr size_t kMaxCachedScratch = size_t{1} << 17;

Scratch& ThreadScratch() {
  thread_local Scratch scratch;
  return scratch;
}
}  // namespace

bool ArcFitOptions::IsValid(std::string* error) const {
  std::string why;
  auto bad = [&why](const char* field, const char* expected, double value) {
    why = Format("arc fit options: %s must be %s, got %g", field, expected, value);
  };
  if (!(std::isfinite(inlier_threshold_mm) && inlier_threshold_mm > 0.0)) {
    bad("inlier_threshold_mm", "a positive number of mm", inlier_threshold_mm);
  } else if (ransac_iterations < 1) {
    bad("ransac_iterations", "at least 1", ransac_iterations);
  } else if (min_arc_points < 3) {
    bad("min_arc_points", "at least 3", min_arc_points);
  } else if (!(min_arc_span_deg >= 0.0 && min_arc_span_deg < 360.0)) {
    bad("min_arc_span_deg", "in [0, 360)", min_arc_span_deg);
  } else if (!(std::isfinite(max_r_over_R) && max_r_over_R > 0.0)) {
    bad("max_r_over_R", "a positive number", max_r_over_R);
  } else if (!(min_r_over_R >= 0.0 && min_r_over_R < max_r_over_R)) {
    bad("min_r_over_R", "in [0, max_r_over_R)", min_r_over_R);
  } else if (!(max_arc_gap_deg >= 1.0 && max_arc_gap_deg <= 360.0)) {
    bad("max_arc_gap_deg", "in [1, 360]", max_arc_gap_deg);
  } else {
    return true;
  }
  if (error != nullptr) {
    *error = why;
  }
  return false;
}

double CircleResidual(const Eigen::Vector2d& p, const Eigen::Vector2d& center, double radius) {
  return std::abs((p - center).norm() - radius);
}

ArcFit FitArc(const std::vector<Eigen::Vector2d>& points, double sphere_radius_mm,
              const ArcFitOptions& options) {
  ArcFit fit;
  std::string options_error;
  if (!options.IsValid(&options_error)) {
    fit.reason = options_error;
    return fit;
  }
  if (!(std::isfinite(sphere_radius_mm) && sphere_radius_mm > 0.0)) {
    Fail(&fit, Format("sphere radius %g mm is not a positive number", sphere_radius_mm));
    return fit;
  }
  const int total = static_cast<int>(std::min<size_t>(points.size(), size_t{1} << 30));
  const double t = options.inlier_threshold_mm;
  const double r_max = options.max_r_over_R * sphere_radius_mm;
  const double r_min = options.min_r_over_R * sphere_radius_mm;

  // Scratch, allocated once and not initialised: the finite points centred on their mean
  // (conditioning of the polynomial fits), their input indices, two selections, and the buckets
  // of the angular analysis.
  const double max_gap_rad = options.max_arc_gap_deg * (kPi / 180.0);
  const size_t np = total;
  const size_t nb = BucketCount(total, max_gap_rad);
  Scratch local;
  Scratch& scratch = 7 * np + 2 * nb <= kMaxCachedScratch ? ThreadScratch() : local;
  double* x = scratch.Doubles(7 * np + 2 * nb);
  double* y = x + np;
  int* orig = scratch.Ints(6 * np + 5 * nb);
  Workspace w;
  w.cur = {orig + np, y + np, y + 2 * np, 0};
  w.other = {orig + 2 * np, y + 3 * np, y + 4 * np, 0};
  w.keep = orig + 3 * np;
  w.angles.bucket_of = orig + 4 * np;
  w.angles.angle = y + 5 * np;
  w.angles.bmin = y + 6 * np;
  w.angles.bmax = w.angles.bmin + nb;
  w.angles.imin = orig + 5 * np;
  w.angles.imax = w.angles.imin + nb;
  w.angles.count = w.angles.imax + nb;
  w.angles.occupied = w.angles.count + nb;
  w.angles.cluster_count = w.angles.occupied + nb;
  int* removed = w.angles.cluster_count + nb;  // per point, for the sequential attempts

  // Finite points, centred on their mean (conditioning of the polynomial fits).
  int n = 0;
  double sum_x = 0.0, sum_y = 0.0;
  for (int i = 0; i < total; ++i) {
    const Eigen::Vector2d& p = points[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
      continue;
    }
    sum_x += p.x();
    sum_y += p.y();
    ++n;
  }
  fit.points = n;
  if (n < options.min_arc_points) {
    Fail(&fit, Format("%d points (< %d)", n, options.min_arc_points));
    return fit;
  }
  const double ox = sum_x / n, oy = sum_y / n;
  // Loads them into x, y and their input indices into orig; returns their number.
  auto load_points = [&]() {
    int k = 0;
    for (int i = 0; i < total; ++i) {
      const Eigen::Vector2d& p = points[i];
      if (!std::isfinite(p.x()) || !std::isfinite(p.y())) {
        continue;
      }
      x[k] = p.x() - ox;
      y[k] = p.y() - oy;
      orig[k] = i;
      ++k;
    }
    w.n = k;
    return k;
  };
  load_points();
  w.n = n;
  w.x = x;
  w.y = y;
  // Score subsample: m points evenly spaced in input order.
  w.m = std::min(n, kScoreSubsample);
  for (int k = 0; k < w.m; ++k) {
    const int i = static_cast<int>((static_cast<int64_t>(2 * k + 1) * n) / (int64_t{2} * w.m));
    w.sub_x[k] = x[i];
    w.sub_y[k] = y[i];
  }
  w.score_x = w.sub_x;
  w.score_y = w.sub_y;

  // Fits from a consensus with radius limit r_hi and fills *f; on failure, with the reason set.
  enum Outcome { kOk, kTooLarge, kFailed };  // kTooLarge: a good arc, but r > r_max
  auto fit_once = [&](double r_hi, ArcFit* f) {
    Circle best;
    if (!Consensus(w, t, r_min, r_hi, options, &best)) {
      Fail(f, Format("no circle with %.2f mm <= r <= %.2f mm through the points (collinear?)",
                     r_min, r_hi));
      return kFailed;
    }
    Refined rf = Refine(&w, t, best);
    Selection& in = w.cur;
    if (!IsFinite(rf.c) || !std::isfinite(rf.cost)) {
      Fail(f, "the refinement diverged");
      return kFailed;
    }
    ArcExtent extent =
        AnalyseArc(in.x, in.y, in.count, rf.c.cx, rf.c.cy, max_gap_rad, &w.angles, w.keep);
    if (extent.kept < in.count) {
      // Drop the stray inliers and refit the arc without them (no re-selection: it would take
      // them back).
      int kept = 0;
      for (int k = 0; k < in.count; ++k) {
        if (!w.keep[k]) {
          continue;
        }
        in.index[kept] = in.index[k];
        in.x[kept] = in.x[k];
        in.y[kept] = in.y[k];
        ++kept;
      }
      in.count = kept;
      if (kept >= 3) {
        RefineGeometric(in.x, in.y, kept, &rf.c, &rf.cost);
      } else {
        rf.cost = Cost(in, rf.c);
      }
      extent = AnalyseArc(in.x, in.y, kept, rf.c.cx, rf.c.cy, kTwoPi, &w.angles, w.keep);
    }
    const Circle& c = rf.c;
    const int count = in.count;
    if (!IsFinite(c) || !std::isfinite(rf.cost)) {
      Fail(f, "the refinement diverged");
      return kFailed;
    }
    f->center = Eigen::Vector2d(c.cx + ox, c.cy + oy);
    f->radius = c.r;
    f->arc_points = count;
    f->rms = count > 0 ? std::sqrt(rf.cost / count) : 0.0;
    f->span_deg = extent.span_deg;
    f->inliers.resize(count);
    for (int k = 0; k < count; ++k) {
      f->inliers[k] = orig[in.index[k]];
    }
    if (count < options.min_arc_points) {
      Fail(f, Format("%d points on the arc (< %d)", count, options.min_arc_points));
    } else if (f->span_deg < options.min_arc_span_deg) {
      Fail(f, Format("arc spans %.1f deg (< %g deg)", f->span_deg, options.min_arc_span_deg));
    } else if (c.r > r_max) {
      Fail(f, Format("r %.2f mm > R %.2f mm", c.r, sphere_radius_mm));
      return kTooLarge;
    } else if (c.r < r_min) {
      Fail(f, Format("r %.2f mm < %.2f mm (too small)", c.r, r_min));
    } else {
      f->ok = true;
      f->reason.clear();
      f->covariance = CircleCovariance(in.x, in.y, count, c, f->rms);
      return kOk;
    }
    return kFailed;
  };

  // Attempts, until one succeeds:
  //  1. the consensus scored on the subsample (the fast, usual case);
  //  2. scored on every point: a small arc among many other points may have too few points in
  //     the subsample to win;
  //  3. sequential consensus: a structure that is not an acceptable arc (a table line, which
  //     circles up to R can hug over more points than a small arc has) is removed with its
  //     inliers and the search repeated on the rest, up to kMaxRemovedStructures times;
  //  4. to explain a failure, circles up to kDiagnosticRadiusFactor times larger admitted.
  // The reason returned is that of attempt 1, unless an attempt found a good arc of a circle
  // larger than the sphere.
  const Outcome first = fit_once(r_max, &fit);
  if (first == kOk) {
    return fit;
  }
  ArcFit too_large;
  if (first == kTooLarge) {
    too_large = fit;
  }
  if (w.m < n) {
    w.m = n;
    w.score_x = x;
    w.score_y = y;
    ArcFit full;
    full.points = fit.points;
    const Outcome outcome = fit_once(r_max, &full);
    if (outcome == kOk) {
      return full;
    }
    if (outcome == kTooLarge && too_large.reason.empty()) {
      too_large = full;
    }
  }
  for (int round = 0; round < kMaxRemovedStructures && w.cur.count > 0; ++round) {
    std::fill(removed, removed + n, 0);
    for (int k = 0; k < w.cur.count; ++k) {
      removed[w.cur.index[k]] = 1;
    }
    int kept = 0;
    for (int i = 0; i < n; ++i) {
      if (removed[i]) {
        continue;
      }
      x[kept] = x[i];
      y[kept] = y[i];
      orig[kept] = orig[i];
      ++kept;
    }
    if (kept == n || kept < options.min_arc_points) {
      break;
    }
    n = kept;
    w.n = n;
    w.m = n;
    ArcFit rest;
    rest.points = fit.points;
    const Outcome outcome = fit_once(r_max, &rest);
    if (outcome == kOk) {
      return rest;
    }
    if (outcome == kTooLarge && too_large.reason.empty()) {
      too_large = rest;
    }
  }
  if (!too_large.reason.empty()) {
    return too_large;
  }
  if (first != kTooLarge) {
    // Back to all the points for the diagnosis.
    ArcFit larger;
    larger.points = fit.points;
    n = load_points();
    w.m = n;
    w.score_x = x;
    w.score_y = y;
    if (fit_once(kDiagnosticRadiusFactor * r_max, &larger) == kTooLarge) {
      return larger;
    }
  }
  return fit;
}

}  // namespace spherecal
