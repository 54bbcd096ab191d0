#pragma once
// Powell's direction-set method (conjugate directions without derivatives) with Brent's line
// search (bracketing by golden-ratio expansion with parabolic extrapolation, then Brent's
// parabolic/golden-section minimiser), as described by Powell (1964) and Brent (1973).
// Used over all tracking parameters at once, the paper's optimiser (Sec. 3.2).
#include <functional>
#include <vector>

#include <Eigen/Core>

namespace tt::track {

struct PowellOptions {
  double ftol = 1e-5;          // stop when an iteration lowers f by less than ftol * |f| (relative)
  int max_iterations = 50;     // iterations = passes over all directions
  long max_evaluations = -1;   // < 0: unlimited
  double line_tol = 0.02;      // Brent's tolerance along a direction, in units of the direction's length
  int line_max_evals = 40;     // per line search
  /// Called after each line search (with the number of line searches so far) and after each
  /// iteration (line < 0): may throw (e.g. tt::Cancelled) to stop.
  std::function<void(int iteration, int line, double f)> on_step;
  /// Maps a point to the feasible set (joint limits); applied after every line search.
  std::function<Eigen::VectorXd(const Eigen::VectorXd&)> project;
};

struct PowellResult {
  Eigen::VectorXd x;
  double f = 0;
  int iterations = 0;
  long evaluations = 0;
  bool converged = false;
};

/// Minimises f from x0 with the initial directions `directions` (their lengths set the first
/// step of each line search); pass the scaled unit vectors for the textbook start.
PowellResult powell_minimize(const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x0,
                             std::vector<Eigen::VectorXd> directions, const PowellOptions& options = {});

/// One line search: minimises g(s) = f(x + s d) near s = 0 (bracket, then Brent). Returns the
/// best s and sets fmin; `evals` counts the calls.
double line_minimize(const std::function<double(double)>& g, double f0, double tol, int max_evals, double& fmin,
                     long& evals);

}  // namespace tt::track
