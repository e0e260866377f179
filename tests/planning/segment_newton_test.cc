#include "core/planning/segment_newton.h"

#include <gtest/gtest.h>

#include <cmath>

namespace palletdock {
namespace {

// The end posture of the clothoid kappa(s) = k0 + c s after length L, by
// composite Simpson on x' = cos(theta(s)), y' = sin(theta(s)) with the exact
// heading theta(s) = k0 s + c s^2 / 2: an integration of its own, neither
// the solver's Gauss-Legendre rule nor its knot form.
SegmentProblem ClothoidEnd(double k0, double c, double length) {
  constexpr int kIntervals = 20000;  // even
  const double h = length / kIntervals;
  double x = 0.0, y = 0.0;
  for (int i = 0; i <= kIntervals; ++i) {
    const double s = i * h;
    const double theta = k0 * s + 0.5 * c * s * s;
    const double w = (i == 0 || i == kIntervals) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    x += w * std::cos(theta);
    y += w * std::sin(theta);
  }
  SegmentProblem problem;
  problem.start_kappa = k0;
  problem.x = x * h / 3.0;
  problem.y = y * h / 3.0;
  problem.theta = std::remainder(k0 * length + 0.5 * c * length * length, 2.0 * M_PI);
  problem.kappa = k0 + c * length;
  return problem;
}

// Given a clothoid's end posture, Newton from a guess 20 % off finds the
// clothoid: curvature linear in s, so the knots at L/3 and 2L/3 are
// k0 + c L/3 and k0 + 2 c L/3, and the length is L.
TEST(SegmentNewtonTest, RecoversAClothoidFromItsIntegratedEnd) {
  struct Case {
    double k0, c, length;
  };
  const Case cases[] = {{0.0, 0.1, 3.0}, {0.2, -0.15, 4.0}, {-0.3, 0.25, 2.5}, {0.0, -0.4, 2.0}};
  for (const Case& k : cases) {
    const SegmentProblem problem = ClothoidEnd(k.k0, k.c, k.length);
    const double k1 = k.k0 + k.c * k.length / 3.0;
    const double k2 = k.k0 + 2.0 * k.c * k.length / 3.0;
    const KnotGuess guess{0.8 * k1, 1.2 * k2, 1.2 * k.length};
    const SegmentNewtonResult r = SolveSegmentNewton(problem, guess, SegmentNewtonOptions{});
    ASSERT_TRUE(r.converged) << k.k0 << " " << k.c << " " << k.length;
    EXPECT_NEAR(r.solution.length, k.length, 1e-6);
    EXPECT_NEAR(r.solution.k1, k1, 1e-6);
    EXPECT_NEAR(r.solution.k2, k2, 1e-6);
    EXPECT_LE(r.position_error, 1e-8);
    EXPECT_LE(r.heading_error, 1e-8);
    // The segment of the knots is the clothoid: a = k0, b = c, no higher terms.
    const CurvatureSegment segment = SegmentFromKnots(problem, r.solution);
    EXPECT_NEAR(segment.a, k.k0, 1e-9);
    EXPECT_NEAR(segment.b, k.c, 1e-6);
    EXPECT_NEAR(segment.c, 0.0, 1e-6);
    EXPECT_NEAR(segment.d, 0.0, 1e-6);
  }
}

// A straight goal: the arc of zero curvature, its length the distance.
TEST(SegmentNewtonTest, StraightAhead) {
  SegmentProblem problem;
  problem.x = 2.5;
  const SegmentNewtonResult r = SolveSegmentNewton(problem, {0.05, -0.05, 2.0}, {});
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.solution.length, 2.5, 1e-8);
  EXPECT_NEAR(r.solution.k1, 0.0, 1e-8);
  EXPECT_NEAR(r.solution.k2, 0.0, 1e-8);
}

// A circle of curvature 1/R through a quarter turn: x = y = R, heading pi/2,
// length pi R / 2 (constant curvature holds the knots at 1/R).
TEST(SegmentNewtonTest, QuarterCircle) {
  const double radius = 2.0;
  SegmentProblem problem{1.0 / radius, radius, radius, M_PI / 2.0, 1.0 / radius};
  const SegmentNewtonResult r =
      SolveSegmentNewton(problem, {0.4, 0.6, 3.0}, SegmentNewtonOptions{});
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.solution.length, M_PI * radius / 2.0, 1e-7);
  EXPECT_NEAR(r.solution.k1, 1.0 / radius, 1e-7);
  EXPECT_NEAR(r.solution.k2, 1.0 / radius, 1e-7);
}

// An iteration budget too small to converge says so.
TEST(SegmentNewtonTest, ReportsNonConvergence) {
  const SegmentProblem problem = ClothoidEnd(0.0, 0.3, 3.0);
  SegmentNewtonOptions options;
  options.max_iterations = 1;
  const SegmentNewtonResult r = SolveSegmentNewton(problem, {0.5, -0.5, 1.0}, options);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.position_error + r.heading_error, 1e-8);
}

}  // namespace
}  // namespace palletdock
