// Powell's direction-set method with Brent's line search on functions with known minima.
#include <gtest/gtest.h>

#include "core/track/powell.hpp"

using namespace tt::track;

TEST(Powell, LineSearchFindsTheParabolaMinimum) {
  long evals = 0;
  double fmin = 0;
  const double s = line_minimize([](double s) { return (s - 3.7) * (s - 3.7) + 1; }, 3.7 * 3.7 + 1, 1e-6, 60, fmin, evals);
  EXPECT_NEAR(s, 3.7, 1e-4);
  EXPECT_NEAR(fmin, 1.0, 1e-8);
  EXPECT_LT(evals, 30);
  // Never returns a worse point than the start (a piecewise-constant function).
  const double s2 = line_minimize([](double s) { return std::floor(std::abs(s - 0.2) * 4); }, 0.0, 1e-3, 40, fmin, evals);
  EXPECT_LE(fmin, 0.0);
  EXPECT_LT(std::abs(s2 - 0.2), 0.25);
}

TEST(Powell, MinimisesACorrelatedQuadraticAndRosenbrock) {
  // Coupled quadratic: conjugate directions converge in a few iterations.
  Eigen::Matrix3d A;
  A << 4, 1.5, 0.5, 1.5, 3, 0.8, 0.5, 0.8, 2;
  const Eigen::Vector3d x_star(1, -2, 0.5);
  auto quad = [&](const Eigen::VectorXd& x) { return (x - x_star).dot(A * (x - x_star)); };
  std::vector<Eigen::VectorXd> dirs;
  for (int i = 0; i < 3; ++i) dirs.push_back(Eigen::VectorXd::Unit(3, i));
  PowellOptions o;
  o.ftol = 1e-12;
  o.line_tol = 1e-7;
  const PowellResult q = powell_minimize(quad, Eigen::VectorXd::Zero(3), dirs, o);
  EXPECT_LT((q.x - x_star).norm(), 1e-4);
  EXPECT_TRUE(q.converged);
  // Rosenbrock's valley.
  auto rosen = [](const Eigen::VectorXd& x) { return 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2); };
  dirs = {Eigen::VectorXd::Unit(2, 0), Eigen::VectorXd::Unit(2, 1)};
  o.max_iterations = 200;
  const PowellResult r = powell_minimize(rosen, Eigen::Vector2d(-1.2, 1), dirs, o);
  EXPECT_LT((r.x - Eigen::Vector2d(1, 1)).norm(), 1e-3);
  EXPECT_LT(r.f, 1e-6);
}

TEST(Powell, ProjectionKeepsThePointFeasible) {
  auto f = [](const Eigen::VectorXd& x) { return (x - Eigen::Vector2d(3, -3)).squaredNorm(); };
  PowellOptions o;
  o.project = [](const Eigen::VectorXd& x) { return Eigen::VectorXd(x.cwiseMax(-1).cwiseMin(1)); };
  const PowellResult r =
      powell_minimize([&](const Eigen::VectorXd& x) { return f(o.project(x)); }, Eigen::Vector2d(0, 0),
                      {Eigen::VectorXd::Unit(2, 0), Eigen::VectorXd::Unit(2, 1)}, o);
  EXPECT_NEAR(r.x[0], 1, 1e-3);
  EXPECT_NEAR(r.x[1], -1, 1e-3);
}
