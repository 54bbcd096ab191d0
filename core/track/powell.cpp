#include "core/track/powell.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tt::track {

namespace {
constexpr double kGold = 1.618033988749895;
constexpr double kCGold = 0.3819660112501051;
constexpr double kTiny = 1e-20;
}  // namespace

double line_minimize(const std::function<double(double)>& g, double f0, double tol, int max_evals, double& fmin,
                     long& evals) {
  int n = 0;
  auto eval = [&](double s) {
    ++n;
    ++evals;
    return g(s);
  };
  // Bracket a minimum: a < b < c (or reversed) with g(b) <= g(a), g(b) <= g(c).
  double a = 0, fa = f0, b = 1, fb = eval(b);
  if (fb > fa) {
    std::swap(a, b);
    std::swap(fa, fb);
  }
  double c = b + kGold * (b - a), fc = eval(c);
  const int bracket_limit = std::max(4, max_evals / 2);
  while (fb > fc && n < bracket_limit) {
    // Parabolic extrapolation, limited to 100 times the current interval.
    const double r = (b - a) * (fb - fc), q = (b - c) * (fb - fa);
    double u = b - ((b - c) * q - (b - a) * r) / (2 * std::copysign(std::max(std::abs(q - r), kTiny), q - r));
    const double ulim = b + 100 * (c - b);
    double fu;
    if ((b - u) * (u - c) > 0) {
      fu = eval(u);
      if (fu < fc) {
        a = b, fa = fb, b = u, fb = fu;
        break;
      }
      if (fu > fb) {
        c = u, fc = fu;
        break;
      }
      u = c + kGold * (c - b);
      fu = eval(u);
    } else if ((c - u) * (u - ulim) > 0) {
      fu = eval(u);
      if (fu < fc) {
        b = c, fb = fc, c = u, fc = fu;
        u = c + kGold * (c - b);
        fu = eval(u);
      }
    } else {
      u = c + kGold * (c - b);
      fu = eval(u);
    }
    a = b, fa = fb, b = c, fb = fc, c = u, fc = fu;
  }
  if (fb > fc) {  // gave up bracketing: take the best point seen
    fmin = fc;
    return c;
  }
  // Brent's method on [a, c] around b.
  double lo = std::min(a, c), hi = std::max(a, c);
  double x = b, w = b, v = b, fx = fb, fw = fb, fv = fb, d = 0, e = 0;
  while (n < max_evals) {
    const double xm = 0.5 * (lo + hi);
    const double tol1 = tol + 1e-10 * std::abs(x), tol2 = 2 * tol1;
    if (std::abs(x - xm) <= tol2 - 0.5 * (hi - lo)) break;
    bool golden = true;
    if (std::abs(e) > tol1) {
      const double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2 * (q - r);
      if (q > 0) p = -p;
      q = std::abs(q);
      const double etemp = e;
      e = d;
      if (!(std::abs(p) >= std::abs(0.5 * q * etemp) || p <= q * (lo - x) || p >= q * (hi - x))) {
        d = p / q;
        const double u = x + d;
        if (u - lo < tol2 || hi - u < tol2) d = std::copysign(tol1, xm - x);
        golden = false;
      }
    }
    if (golden) {
      e = (x >= xm) ? lo - x : hi - x;
      d = kCGold * e;
    }
    const double u = std::abs(d) >= tol1 ? x + d : x + std::copysign(tol1, d);
    const double fu = eval(u);
    if (fu <= fx) {
      if (u >= x) lo = x;
      else hi = x;
      v = w, fv = fw, w = x, fw = fx, x = u, fx = fu;
    } else {
      if (u < x) lo = u;
      else hi = u;
      if (fu <= fw || w == x) {
        v = w, fv = fw, w = u, fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u, fv = fu;
      }
    }
  }
  if (f0 <= fx) {  // never return a point worse than the start
    fmin = f0;
    return 0;
  }
  fmin = fx;
  return x;
}

PowellResult powell_minimize(const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x0,
                             std::vector<Eigen::VectorXd> dirs, const PowellOptions& o) {
  PowellResult res;
  Eigen::VectorXd x = o.project ? o.project(x0) : x0;
  double fx = f(x);
  res.evaluations = 1;
  auto budget_left = [&] { return o.max_evaluations < 0 || res.evaluations < o.max_evaluations; };
  auto line = [&](const Eigen::VectorXd& d, double& fcur) {
    double fmin = fcur;
    const double s = line_minimize([&](double s) { return f(x + s * d); }, fcur, o.line_tol, o.line_max_evals, fmin,
                                   res.evaluations);
    if (s != 0) {
      x += s * d;
      if (o.project) x = o.project(x);
      fcur = fmin;
    }
  };
  int lines = 0;
  for (res.iterations = 0; res.iterations < o.max_iterations && budget_left(); ++res.iterations) {
    const double f_start = fx;
    const Eigen::VectorXd x_start = x;
    double biggest = 0;
    size_t ibig = 0;
    for (size_t i = 0; i < dirs.size() && budget_left(); ++i) {
      const double before = fx;
      line(dirs[i], fx);
      if (before - fx > biggest) {
        biggest = before - fx;
        ibig = i;
      }
      if (o.on_step) o.on_step(res.iterations, ++lines, fx);
    }
    if (2 * (f_start - fx) <= o.ftol * (std::abs(f_start) + std::abs(fx)) + kTiny) {
      res.converged = true;
      ++res.iterations;
      break;
    }
    // Extrapolated point and the new direction (Powell's test for replacing a direction).
    const Eigen::VectorXd dnew = x - x_start;
    Eigen::VectorXd xe = x + dnew;
    if (o.project) xe = o.project(xe);
    const double fe = f(xe);
    ++res.evaluations;
    if (fe < f_start) {
      const double t = 2 * (f_start - 2 * fx + fe) * std::pow(f_start - fx - biggest, 2) -
                       biggest * std::pow(f_start - fe, 2);
      if (t < 0 && dnew.squaredNorm() > 0) {
        line(dnew, fx);
        dirs[ibig] = dirs.back();
        dirs.back() = dnew;
      }
    }
    if (o.on_step) o.on_step(res.iterations, -1, fx);
  }
  res.x = x;
  res.f = fx;
  return res;
}

}  // namespace tt::track
