#include "kernels/fits.h"

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <gsl/gsl_sf_zeta.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>

#include "fracture/power_law.h"

namespace clinker::kernels {
namespace {

constexpr double kPFloor = 1e-12;  // P clamped into [1e-12, 1 - 1e-12] in ln P, ln(1 - P)

// The covariance of the problem's one parameter block x ((J^T J)^-1, dense) into c; false when
// Ceres cannot compute it. Ceres then logs a glog warning on stderr ("Jacobian matrix is rank
// deficient", after "Logging before InitGoogleLogging()"); the fit's own message says so in words
// a user can act on, so glog is held to errors meanwhile (fits run on one thread).
bool block_covariance(ceres::Problem& problem, const double* x, double* c) {
  const int saved = FLAGS_minloglevel;
  FLAGS_minloglevel = google::GLOG_ERROR;
  ceres::Covariance covariance(ceres::Covariance::Options{});
  const std::vector<std::pair<const double*, const double*>> blocks{{x, x}};
  const bool ok = covariance.Compute(blocks, &problem) && covariance.GetCovarianceBlock(x, x, c);
  FLAGS_minloglevel = saved;
  return ok;
}

// Binomial log-likelihood term from z = -ln(1 - P) >= 0.
template <typename T>
T binomial_term(const T& z_in, double k, double n) {
  T z = z_in;
  if (z < T(kPFloor)) z = T(kPFloor);
  T log_p = log(-expm1(-z));
  return k * log_p - (n - k) * z;
}

struct WeibullNll {
  std::vector<BinomialPoint> pts;
  template <typename T>
  bool operator()(const T* x, T* cost) const {  // x = (ln e0, ln m)
    T s = T(0);
    for (const auto& p : pts) {
      T z = exp(exp(x[1]) * (log(T(p.specific_energy)) - x[0]));
      s += binomial_term(z, double(p.fragmented), double(p.replicas));
    }
    *cost = -s;
    return true;
  }
};

struct WeibullSizedNll {
  std::vector<BinomialPoint> pts;
  double d_ref;
  template <typename T>
  bool operator()(const T* x, T* cost) const {  // x = (ln e50_ref, lambda, ln m)
    T s = T(0);
    for (const auto& p : pts) {
      T log_e50 = x[0] - x[1] * std::log(p.size / d_ref);
      T z = std::log(2.0) * exp(exp(x[2]) * (log(T(p.specific_energy)) - log_e50));
      s += binomial_term(z, double(p.fragmented), double(p.replicas));
    }
    *cost = -s;
    return true;
  }
};

// ln(1 + exp(z)) without overflow (softplus).
template <typename T>
T softplus(const T& z) {
  if (z > T(30)) return z + log1p(exp(-z));
  return log1p(exp(z));
}

struct WeibullFiniteNll {
  std::vector<BinomialPoint> pts;
  template <typename T>
  bool operator()(const T* x, T* cost) const {  // x = (ln e_inf, ln d0, ln phi, ln m)
    T s = T(0);
    for (const auto& p : pts) {
      T log_e50 = x[0] + softplus(T(exp(x[2]) * (x[1] - std::log(p.size))));
      T z = std::log(2.0) * exp(exp(x[3]) * (log(T(p.specific_energy)) - log_e50));
      s += binomial_term(z, double(p.fragmented), double(p.replicas));
    }
    *cost = -s;
    return true;
  }
};

struct VogelPeukertNll {
  std::vector<BinomialPoint> pts;
  template <typename T>
  bool operator()(const T* x, T* cost) const {  // x = (ln f_mat, ln w_min)
    T s = T(0);
    for (const auto& p : pts) {
      T z = exp(x[0]) * (T(p.size * p.specific_energy) - exp(x[1]));
      s += binomial_term(z, double(p.fragmented), double(p.replicas));
    }
    *cost = -s;
    return true;
  }
};

inline bool all_finite(double v) { return std::isfinite(v); }
template <typename T, int N>
bool all_finite(const ceres::Jet<T, N>& j) {
  return std::isfinite(j.a) && j.v.allFinite();
}

// A cost functor whose evaluation is invalid (returns false) when the cost or any derivative
// is not finite. Near complete separation the modulus runs off: z = exp(m (ln e - ln e0))
// overflows and its derivative times exp(-z) = 0 is 0 * inf = NaN while the cost stays finite.
// Ceres' Wolfe line search then aborts the process ("f_low input to Wolfe Zoom invalid", seen
// in the shipped campaign's fits); an invalid evaluation instead makes it shorten the step.
template <class F>
struct FiniteOrInvalid {
  F f;
  template <typename T>
  bool operator()(const T* x, T* cost) const {
    return f(x, cost) && all_finite(*cost);
  }
};

// Minimises the functor's cost from each start; returns the best x, its cost and the
// covariance of x (inverse of the central-difference Hessian of the autodiff gradient).
template <int N, class F>
bool minimise(const F& f, const std::vector<std::array<double, N>>& starts,
              std::array<double, N>* x, double* cost, Eigen::Matrix<double, N, N>* cov,
              std::string* message) {
  using Checked = FiniteOrInvalid<F>;
  ceres::GradientProblem problem(new ceres::AutoDiffFirstOrderFunction<Checked, N>(new Checked{f}));
  ceres::GradientProblemSolver::Options options;
  options.max_num_iterations = 1000;
  options.logging_type = ceres::SILENT;
  options.gradient_tolerance = 1e-12;
  options.function_tolerance = 1e-14;
  bool any = false;
  for (const auto& s : starts) {
    std::array<double, N> y = s;
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(options, problem, y.data(), &summary);
    if (!summary.IsSolutionUsable() || !std::isfinite(summary.final_cost)) continue;
    if (!any || summary.final_cost < *cost) {
      any = true;
      *x = y;
      *cost = summary.final_cost;
      *message = summary.message;
    }
  }
  if (!any) {
    *message = "the solver found no usable solution from any start";
    return false;
  }
  Eigen::Matrix<double, N, N> h;
  for (int i = 0; i < N; ++i) {
    std::array<double, N> a = *x, b = *x;
    const double step = 1e-5 * std::max(1.0, std::abs((*x)[i]));
    a[i] += step, b[i] -= step;
    double ca, cb, ga[N], gb[N];
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const bool ok = problem.Evaluate(a.data(), &ca, ga) && problem.Evaluate(b.data(), &cb, gb);
    for (int j = 0; j < N; ++j) h(i, j) = ok ? (ga[j] - gb[j]) / (2 * step) : nan;
  }
  h = 0.5 * (h + h.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(h);
  if (!h.allFinite() || !eig.eigenvalues().allFinite() || !(eig.eigenvalues().minCoeff() > 0)) {
    *message = "the likelihood is flat or not concave at its maximum: parameters not identified";
    *cov = Eigen::Matrix<double, N, N>::Constant(std::numeric_limits<double>::quiet_NaN());
    return false;
  }
  *cov = h.inverse();
  return true;
}

// Needs a point with a fragmented replica and one with an intact replica.
bool identifiable(const std::vector<BinomialPoint>& pts, std::string* why) {
  int64_t k = 0, n = 0;
  for (const auto& p : pts) k += p.fragmented, n += p.replicas;
  if (n == 0)
    *why = "no replicas";
  else if (k == 0)
    *why = "no replica fragmented: P = 0 at every energy, no fit";
  else if (k == n)
    *why = "every replica fragmented: P = 1 at every energy, no fit";
  else
    return true;
  return false;
}

// True when the fragmented and intact replicas are separated in e (every point below some
// energy has P = 0, every point above it P = 1): the likelihood then grows without bound as
// the modulus does, and the maximum does not exist (only the bracket of e50 is known).
bool separated(const std::vector<BinomialPoint>& pts, std::string* why) {
  double below = 0, above = 1e300;  // largest e with k = 0 ... smallest e with k = n
  for (const auto& p : pts) {
    if (p.fragmented > 0 && p.fragmented < p.replicas) return false;
    if (p.fragmented == 0) below = std::max(below, p.specific_energy);
    if (p.fragmented == p.replicas) above = std::min(above, p.specific_energy);
  }
  if (!(below < above)) return false;
  *why = fmt::format(
      "complete separation: P = 0 up to {:.4g} J/kg and P = 1 from {:.4g} J/kg, so the "
      "maximum-likelihood modulus is infinite; e50 lies between the two",
      below, above);
  return true;
}

template <int N>
void to_natural(Fit* fit, const Eigen::Matrix<double, N, N>& cov_theta,
                const Eigen::Matrix<double, N, N>& jacobian) {
  Eigen::Matrix<double, N, N> c = jacobian * cov_theta * jacobian.transpose();
  fit->covariance.assign(c.data(), c.data() + N * N);  // symmetric: order irrelevant
}

std::vector<double> log_energies(const std::vector<BinomialPoint>& pts) {
  std::vector<double> v;
  for (const auto& p : pts) v.push_back(std::log(p.specific_energy));
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

}  // namespace

double Fit::value(std::string_view name) const {
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return values[k];
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double Fit::error(std::string_view name) const {
  const std::size_t n = names.size();
  for (std::size_t k = 0; k < n; ++k) {
    if (names[k] == name && covariance.size() == n * n) return std::sqrt(covariance[k * n + k]);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

Fit fit_weibull(const std::vector<BinomialPoint>& pts) {
  Fit fit;
  fit.form = "weibull";
  fit.names = {"e0", "modulus"};
  fit.units = {"J/kg", "1"};
  fit.points = int64_t(pts.size());
  if (!identifiable(pts, &fit.message) || separated(pts, &fit.message)) return fit;
  std::vector<std::array<double, 2>> starts;
  for (double le : log_energies(pts)) {
    for (double m : {0.7, 2.0, 5.0}) starts.push_back({le, std::log(m)});
  }
  std::array<double, 2> x{};
  double cost = 0;
  Eigen::Matrix2d cov;
  fit.converged = minimise<2>(WeibullNll{pts}, starts, &x, &cost, &cov, &fit.message);
  fit.values = {std::exp(x[0]), std::exp(x[1])};
  fit.log_likelihood = -cost;
  Eigen::Matrix2d j = Eigen::Vector2d(fit.values[0], fit.values[1]).asDiagonal();
  to_natural<2>(&fit, cov, j);
  return fit;
}

Fit fit_weibull_sized(const std::vector<BinomialPoint>& pts, double d_ref) {
  Fit fit;
  fit.form = "weibull_sized";
  fit.names = {"e50_ref", "d_ref", "size_exponent", "modulus"};
  fit.units = {"J/kg", "m", "1", "1"};
  fit.points = int64_t(pts.size());
  if (!identifiable(pts, &fit.message)) return fit;
  std::vector<std::array<double, 3>> starts;
  for (double le : log_energies(pts)) {
    for (double m : {0.7, 2.0, 5.0}) {
      for (double lambda : {0.0, 1.0}) starts.push_back({le, lambda, std::log(m)});
    }
  }
  std::array<double, 3> x{};
  double cost = 0;
  Eigen::Matrix3d cov;
  fit.converged = minimise<3>(WeibullSizedNll{pts, d_ref}, starts, &x, &cost, &cov, &fit.message);
  fit.values = {std::exp(x[0]), d_ref, x[1], std::exp(x[2])};
  fit.log_likelihood = -cost;
  Eigen::Matrix3d j = Eigen::Vector3d(fit.values[0], 1.0, fit.values[3]).asDiagonal();
  Eigen::Matrix3d c = j * cov * j.transpose();
  // d_ref is fixed: its row and column are zero.
  fit.covariance.assign(16, 0.0);
  const int map[3] = {0, 2, 3};
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) fit.covariance[map[a] * 4 + map[b]] = c(a, b);
  }
  return fit;
}

Fit fit_vogel_peukert(const std::vector<BinomialPoint>& pts) {
  Fit fit;
  fit.form = "vogel_peukert";
  fit.names = {"f_mat", "w_min"};
  fit.units = {"kg/J/m", "J*m/kg"};
  fit.points = int64_t(pts.size());
  if (!identifiable(pts, &fit.message)) return fit;
  // Starts: w_min below the smallest d e that fragmented, f_mat from P = 1/2 at the others.
  double w_first = 1e300;
  std::vector<double> de;
  for (const auto& p : pts) {
    de.push_back(p.size * p.specific_energy);
    if (p.fragmented > 0) w_first = std::min(w_first, p.size * p.specific_energy);
  }
  std::vector<std::array<double, 2>> starts;
  for (double w : {0.1, 0.5, 0.9}) {
    for (double x : de) {
      const double excess = x - w * w_first;
      if (excess > 0) starts.push_back({std::log(std::log(2.0) / excess), std::log(w * w_first)});
    }
  }
  std::array<double, 2> x{};
  double cost = 0;
  Eigen::Matrix2d cov;
  fit.converged = minimise<2>(VogelPeukertNll{pts}, starts, &x, &cost, &cov, &fit.message);
  fit.values = {std::exp(x[0]), std::exp(x[1])};
  fit.log_likelihood = -cost;
  Eigen::Matrix2d j = Eigen::Vector2d(fit.values[0], fit.values[1]).asDiagonal();
  to_natural<2>(&fit, cov, j);
  return fit;
}

// Start values of d0 for the finite-size form: below, inside and above the simulated sizes.
std::vector<double> d0_starts(const std::vector<double>& sizes) {
  const auto [lo, hi] = std::minmax_element(sizes.begin(), sizes.end());
  return {std::log(*lo / 3), 0.5 * (std::log(*lo) + std::log(*hi)), std::log(*hi * 3)};
}

Fit fit_weibull_finite(const std::vector<BinomialPoint>& pts) {
  Fit fit;
  fit.form = "weibull_finite";
  fit.names = {"e_inf", "d0", "phi", "modulus"};
  fit.units = {"J/kg", "m", "1", "1"};
  fit.points = int64_t(pts.size());
  if (!identifiable(pts, &fit.message)) return fit;
  std::vector<double> sizes;
  for (const auto& p : pts) sizes.push_back(p.size);
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  if (sizes.size() < 3) {
    fit.message = fmt::format("{} size(s): the finite-size form needs 3", sizes.size());
    return fit;
  }
  std::vector<std::array<double, 4>> starts;
  std::vector<double> les = log_energies(pts);
  if (les.size() > 4) {
    std::vector<double> q;
    for (int k = 0; k < 4; ++k) q.push_back(les[std::size_t(k * int(les.size() - 1) / 3)]);
    les = std::move(q);
  }
  for (double le : les) {
    for (double ld0 : d0_starts(sizes)) {
      for (double phi : {0.5, 2.0}) {
        for (double m : {0.7, 2.0, 5.0}) starts.push_back({le, ld0, std::log(phi), std::log(m)});
      }
    }
  }
  std::array<double, 4> x{};
  double cost = 0;
  Eigen::Matrix4d cov;
  fit.converged = minimise<4>(WeibullFiniteNll{pts}, starts, &x, &cost, &cov, &fit.message);
  fit.values = {std::exp(x[0]), std::exp(x[1]), std::exp(x[2]), std::exp(x[3])};
  fit.log_likelihood = -cost;
  Eigen::Matrix4d j =
      Eigen::Vector4d(fit.values[0], fit.values[1], fit.values[2], fit.values[3]).asDiagonal();
  to_natural<4>(&fit, cov, j);
  return fit;
}

void weibull_median(const Fit& w, double* e50, double* error) {
  const double e0 = w.values.at(0), m = w.values.at(1);
  *e50 = e0 * std::pow(std::log(2.0), 1.0 / m);
  // ln e50 = ln e0 + ln(ln 2)/m: gradient in (e0, m).
  const double g0 = 1.0 / e0, g1 = -std::log(std::log(2.0)) / (m * m);
  const auto& c = w.covariance;
  const double var = g0 * g0 * c[0] + 2 * g0 * g1 * c[1] + g1 * g1 * c[3];
  *error = *e50 * std::sqrt(std::max(0.0, var));
}

Fit fit_size_scaling(const std::vector<double>& sizes, const std::vector<double>& e50,
                     const std::vector<double>& e50_error, double d_ref) {
  Fit fit;
  fit.form = "power_law";
  fit.names = {"e50_ref", "d_ref", "size_exponent"};
  fit.units = {"J/kg", "m", "1"};
  fit.points = int64_t(sizes.size());
  if (sizes.size() < 2) {
    fit.message =
        fmt::format("{} size(s) with a Weibull fit: the size scaling needs 2", sizes.size());
    return fit;
  }
  // ln e50 = c - λ ln(d/d_ref), weights 1/var(ln e50).
  Eigen::MatrixXd a(sizes.size(), 2);
  Eigen::VectorXd y(sizes.size()), w(sizes.size());
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    a(k, 0) = 1;
    a(k, 1) = -std::log(sizes[k] / d_ref);
    y(k) = std::log(e50[k]);
    const double rel = e50_error[k] / e50[k];
    w(k) = 1.0 / std::max(rel * rel, 1e-6);
  }
  Eigen::Matrix2d normal = a.transpose() * w.asDiagonal() * a;
  Eigen::Vector2d beta = normal.ldlt().solve(a.transpose() * w.asDiagonal() * y);
  Eigen::Matrix2d cov = normal.inverse();
  fit.values = {std::exp(beta(0)), d_ref, beta(1)};
  const double g = fit.values[0];
  fit.covariance = {g * g * cov(0, 0), 0, g * cov(0, 1), 0, 0, 0, g * cov(0, 1), 0, cov(1, 1)};
  double chi2 = 0;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const double r = y(k) - (a.row(k) * beta)(0);
    chi2 += w(k) * r * r;
  }
  fit.log_likelihood = -0.5 * chi2;
  fit.converged = true;
  fit.message = fmt::format("weighted least squares on ln e50, chi2 = {:.3g} for {} dof", chi2,
                            sizes.size() - 2);
  return fit;
}

namespace {
struct FiniteSizeResidual {
  double log_d, log_e50, sigma;
  template <typename T>
  bool operator()(const T* x, T* r) const {  // x = (ln e_inf, ln d0, ln phi)
    r[0] = (T(log_e50) - x[0] - softplus(T(exp(x[2]) * (x[1] - log_d)))) / sigma;
    return true;
  }
};
}  // namespace

Fit fit_size_scaling_finite(const std::vector<double>& sizes, const std::vector<double>& e50,
                            const std::vector<double>& e50_error) {
  Fit fit;
  fit.form = "size_scaling_finite";
  fit.names = {"e_inf", "d0", "phi"};
  fit.units = {"J/kg", "m", "1"};
  fit.points = int64_t(sizes.size());
  if (sizes.size() < 3) {
    fit.message =
        fmt::format("{} size(s) with a Weibull fit: the finite-size form needs 3", sizes.size());
    return fit;
  }
  double best_cost = 1e300;
  std::array<double, 3> best{};
  for (double le : {std::log(*std::min_element(e50.begin(), e50.end())) - 0.5,
                    std::log(*std::min_element(e50.begin(), e50.end()))}) {
    for (double ld0 : d0_starts(sizes)) {
      for (double phi : {0.5, 1.0, 2.0}) {
        std::array<double, 3> x{le, ld0, std::log(phi)};
        ceres::Problem problem;
        for (std::size_t k = 0; k < sizes.size(); ++k) {
          const double rel = std::max(e50_error[k] / e50[k], 1e-3);
          problem.AddResidualBlock(
              new ceres::AutoDiffCostFunction<FiniteSizeResidual, 1, 3>(
                  new FiniteSizeResidual{std::log(sizes[k]), std::log(e50[k]), rel}),
              nullptr, x.data());
        }
        problem.SetParameterLowerBound(x.data(), 2, std::log(0.05));
        problem.SetParameterUpperBound(x.data(), 2, std::log(20.0));
        ceres::Solver::Options options;
        options.logging_type = ceres::SILENT;
        options.max_num_iterations = 500;
        ceres::Solver::Summary summary;
        ceres::Solve(options, &problem, &summary);
        if (summary.IsSolutionUsable() && summary.final_cost < best_cost) {
          best_cost = summary.final_cost, best = x;
        }
      }
    }
  }
  if (!(best_cost < 1e300)) {
    fit.message = "the solver found no usable solution from any start";
    return fit;
  }
  // Covariance at the best point: (J^T J)^-1 with the delta-method errors as known sigmas (not
  // rescaled by the residuals: with 3 sizes there are no degrees of freedom left).
  std::array<double, 3> x = best;
  ceres::Problem problem;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const double rel = std::max(e50_error[k] / e50[k], 1e-3);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FiniteSizeResidual, 1, 3>(
                                 new FiniteSizeResidual{std::log(sizes[k]), std::log(e50[k]), rel}),
                             nullptr, x.data());
  }
  fit.values = {std::exp(x[0]), std::exp(x[1]), std::exp(x[2])};
  fit.log_likelihood = -best_cost;  // -chi2/2
  fit.message = fmt::format("weighted least squares on ln e50, chi2 = {:.3g} for {} dof",
                            2 * best_cost, sizes.size() - 3);
  double c[9];
  if (block_covariance(problem, x.data(), c)) {
    Eigen::Matrix3d cov = Eigen::Map<Eigen::Matrix3d>(c);
    Eigen::Matrix3d j = Eigen::Vector3d(fit.values[0], fit.values[1], fit.values[2]).asDiagonal();
    to_natural<3>(&fit, cov, j);
    fit.converged = std::all_of(c, c + 9, [](double v) { return std::isfinite(v); });
  }
  if (!fit.converged) fit.message += "; covariance not computable (parameters not identified)";
  return fit;
}

double SizeLaw::e50(double d) const {
  if (form == "power_law") return values[0] * std::pow(d / values[1], -values[2]);
  if (form == "finite") return values[0] * (1 + std::pow(values[1] / d, values[2]));
  return std::numeric_limits<double>::quiet_NaN();
}

double SizeLaw::log_error(double d) const {
  if (form.empty() || covariance.size() != 9) return std::numeric_limits<double>::quiet_NaN();
  double g[3];
  for (int k = 0; k < 3; ++k) {
    SizeLaw a = *this, b = *this;
    const double h = 1e-6 * std::max(std::abs(values[k]), 1e-300);
    a.values[k] += h, b.values[k] -= h;
    g[k] = (std::log(a.e50(d)) - std::log(b.e50(d))) / (2 * h);
  }
  double v = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) v += g[i] * covariance[i * 3 + j] * g[j];
  }
  return std::sqrt(std::max(0.0, v));
}

SizeLaw size_law(const Fit& f, double d_ref) {
  SizeLaw law;
  if (f.form == "vogel_peukert" && f.converged && f.values.size() == 2 && d_ref > 0) {
    const double fm = f.values[0], w = f.values[1], ln2 = std::log(2.0);
    law.form = "power_law";
    law.values = {(w + ln2 / fm) / d_ref, d_ref, 1.0};
    law.covariance.assign(9, 0.0);
    if (f.covariance.size() == 4) {
      const double g_f = -ln2 / (fm * fm) / d_ref, g_w = 1.0 / d_ref;  // d e50_ref / d (f, w)
      law.covariance[0] = g_f * g_f * f.covariance[0] + 2 * g_f * g_w * f.covariance[1] +
                          g_w * g_w * f.covariance[3];
    }
    return law;
  }
  if (!f.converged || f.values.size() < 3) return law;
  const std::size_t n = f.values.size();
  if (f.form == "weibull_sized" || f.form == "power_law") {
    law.form = "power_law";
  } else if (f.form == "weibull_finite" || f.form == "size_scaling_finite") {
    law.form = "finite";
  } else {
    return law;
  }
  law.values.assign(f.values.begin(), f.values.begin() + 3);
  law.covariance.assign(9, 0.0);
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) {
      if (f.covariance.size() == n * n) law.covariance[i * 3 + j] = f.covariance[i * n + j];
    }
  }
  return law;
}

namespace {
struct T10Residual {
  double e, t;
  template <typename T>
  bool operator()(const T* p, T* r) const {  // p = (A, b)
    r[0] = T(t) - p[0] * (1.0 - exp(-p[1] * e));
    return true;
  }
};
}  // namespace

Fit fit_t10(const std::vector<double>& specific_energy, const std::vector<double>& t10) {
  Fit fit;
  fit.form = "t10_jk";
  fit.names = {"A", "b"};
  fit.units = {"%", "t/kWh"};
  fit.points = int64_t(t10.size());
  double t_max = 0, e_sum = 0;
  for (std::size_t k = 0; k < t10.size(); ++k) {
    t_max = std::max(t_max, t10[k]);
    e_sum += specific_energy[k] / kJoulePerKgPerKwhPerTonne;
  }
  if (t10.size() < 3 || !(t_max > 0)) {
    fit.message = t10.size() < 3 ? "fewer than 3 points" : "t10 = 0 at every point: no fit";
    return fit;
  }
  double p[2] = {std::min(100.0, 1.5 * t_max), double(t10.size()) / e_sum};
  ceres::Problem problem;
  for (std::size_t k = 0; k < t10.size(); ++k) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<T10Residual, 1, 2>(new T10Residual{
                                 specific_energy[k] / kJoulePerKgPerKwhPerTonne, t10[k]}),
                             nullptr, p);
  }
  problem.SetParameterLowerBound(p, 0, 0.0);
  problem.SetParameterUpperBound(p, 0, 100.0);
  problem.SetParameterLowerBound(p, 1, 0.0);
  ceres::Solver::Options options;
  options.logging_type = ceres::SILENT;
  options.max_num_iterations = 500;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  fit.values = {p[0], p[1]};
  fit.message = summary.BriefReport();
  fit.log_likelihood = -summary.final_cost;  // Ceres' cost is SSR/2
  double c[4];
  const double dof = double(t10.size()) - 2;
  if (summary.IsSolutionUsable() && dof > 0 && block_covariance(problem, p, c)) {
    const double s2 = 2 * summary.final_cost / dof;  // residual variance
    fit.covariance = {c[0] * s2, c[1] * s2, c[2] * s2, c[3] * s2};
    fit.converged = summary.termination_type == ceres::CONVERGENCE;
  } else {
    fit.message += "; covariance not computable (parameters not identified)";
  }
  return fit;
}

double tn_from_t10(double t10, double beta) {
  const double f = std::clamp(t10 / 100.0, 0.0, 1.0);
  return 100.0 * (1.0 - std::pow(1.0 - f, beta));
}

namespace {
struct TnResidual {
  double t10, tn;
  template <typename T>
  bool operator()(const T* x, T* r) const {  // x = ln beta
    r[0] = T(tn) - 100.0 * (1.0 - exp(exp(x[0]) * std::log1p(-t10 / 100.0)));
    return true;
  }
};
}  // namespace

std::vector<Fit> fit_tn_family(const std::vector<double>& t10, const std::vector<double>& tn,
                               const std::vector<char>& resolved) {
  const std::size_t nn = kTn.size();
  std::vector<Fit> out;
  for (std::size_t j = 0; j < nn; ++j) {
    Fit fit;
    fit.form = "tn_t10";
    fit.names = {"beta"};
    fit.units = {"1"};
    const std::size_t i10 = std::size_t(std::find(kTn.begin(), kTn.end(), 10.0) - kTn.begin());
    std::vector<double> a, b;
    int64_t unresolved = 0, uninformative = 0;
    for (std::size_t k = 0; k < t10.size(); ++k) {
      if (!resolved[k * nn + j] || !resolved[k * nn + i10]) {
        ++unresolved;
      } else if (!(t10[k] > 0 && t10[k] < 100)) {
        ++uninformative;  // t_n = t10 = 0 (or 100) for every beta
      } else {
        a.push_back(t10[k]), b.push_back(tn[k * nn + j]);
      }
    }
    fit.points = int64_t(a.size());
    if (kTn[j] == 10.0) {
      fit.values = {1.0};
      fit.covariance = {0.0};
      fit.converged = true;
      fit.message = "t10 itself: beta = 1 exactly";
      out.push_back(fit);
      continue;
    }
    const std::string counts = fmt::format(
        "{} replicas with 0 < t10 < 100 % resolve t_{} ({} cannot: d/{} or d/10 is below one "
        "element's diameter; {} have t10 = 0 or 100 %)",
        a.size(), kTn[j], unresolved, kTn[j], uninformative);
    const double max_tn = b.empty() ? 0.0 : *std::max_element(b.begin(), b.end());
    const double min_tn = b.empty() ? 0.0 : *std::min_element(b.begin(), b.end());
    if (a.size() < 2 || !(max_tn > 0) || min_tn >= 100) {
      fit.message = counts + (a.size() < 2 ? ": fewer than 2, not fitted"
                                           : ": t_n is 0 (or 100 %) at every one, not identified");
      out.push_back(fit);
      continue;
    }
    double x = 0;  // beta = 1
    ceres::Problem problem;
    for (std::size_t k = 0; k < a.size(); ++k) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<TnResidual, 1, 1>(new TnResidual{a[k], b[k]}), nullptr,
          &x);
    }
    problem.SetParameterLowerBound(&x, 0, -12.0);
    problem.SetParameterUpperBound(&x, 0, 12.0);
    ceres::Solver::Options options;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    fit.values = {std::exp(x)};
    fit.log_likelihood = -summary.final_cost;
    double c = 0;
    const double dof = double(a.size()) - 1;
    if (summary.IsSolutionUsable() && std::abs(x) < 11.9 && block_covariance(problem, &x, &c)) {
      const double s2 = 2 * summary.final_cost / dof;
      fit.covariance = {c * s2 * fit.values[0] * fit.values[0]};
      fit.converged = summary.termination_type == ceres::CONVERGENCE;
      fit.message = counts + "; " + summary.BriefReport();
    } else {
      fit.message = counts + ": beta at its bound or not identified";
    }
    out.push_back(fit);
  }
  return out;
}

namespace {

struct CsnChoice {
  double x_min = 1, alpha = 0, sigma = 0, ks = 1e300;
  int64_t tail = 0;
  bool ok = false;
};

// KS distance between the tail x >= x_min (sorted) and the fitted discrete law.
double ks_distance(const std::vector<double>& sorted, std::size_t first, double x_min,
                   double alpha) {
  const double n = double(sorted.size() - first);
  const double z0 = gsl_sf_hzeta(alpha, x_min);
  double d = 0;
  std::size_t i = first;
  while (i < sorted.size()) {
    const double x = sorted[i];
    std::size_t j = i;
    while (j < sorted.size() && sorted[j] == x) ++j;
    const double empirical = double(j - first) / n;                // P(X <= x)
    const double model = 1.0 - gsl_sf_hzeta(alpha, x + 1.0) / z0;  // P(X <= x)
    const double below_e = double(i - first) / n;
    const double below_m = 1.0 - gsl_sf_hzeta(alpha, x) / z0;
    d = std::max({d, std::abs(empirical - model), std::abs(below_e - below_m)});
    i = j;
  }
  return d;
}

CsnChoice choose(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  CsnChoice best;
  std::size_t first = 0;
  int candidates = 0;
  while (first < v.size() && candidates < 40) {
    const double x_min = v[first];
    const std::size_t tail = v.size() - first;
    if (tail < 10) break;  // too few values to fit (our choice)
    std::size_t distinct = 0;
    for (std::size_t i = first; i < v.size(); ++i) {
      if (i == first || v[i] != v[i - 1]) ++distinct;
    }
    if (distinct < 2) break;
    ++candidates;
    try {
      fracture::PowerLawOptions o;
      o.x_min = x_min;
      o.discrete = true;
      auto f = fracture::fit_power_law(std::span(v.data() + first, tail), o);
      if (f.exponent < 11.9) {
        const double ks = ks_distance(v, first, x_min, f.exponent);
        if (ks < best.ks) {
          best = {x_min, f.exponent, f.standard_error, ks, int64_t(tail), true};
        }
      }
    } catch (const std::exception&) {
    }
    while (first < v.size() && v[first] == x_min) ++first;
  }
  return best;
}

}  // namespace

PowerLawCsn fit_power_law_csn(const std::vector<double>& all_values, int bootstrap, uint64_t seed,
                              double confidence, double smallest_k) {
  PowerLawCsn r;
  r.samples = int64_t(all_values.size());
  r.confidence = confidence;
  r.smallest_k = smallest_k;
  std::vector<double> values;
  for (double x : all_values) {
    if (x >= smallest_k) values.push_back(x);
  }
  r.left_out = int64_t(all_values.size() - values.size());
  const std::string left_out = r.left_out > 0
                                   ? fmt::format("; {} of {} values below {} left out", r.left_out,
                                                 all_values.size(), smallest_k)
                                   : std::string();
  const CsnChoice c = choose(values);
  if (!c.ok) {
    r.message = fmt::format(
        "{} small fragments: no k_min >= {} leaves >= 10 values of >= 2 distinct sizes with a "
        "power law below the fit's bound (alpha < 12){}",
        values.size(), smallest_k, left_out);
    return r;
  }
  r.exponent = c.alpha;
  r.standard_error = c.sigma;
  r.x_min = c.x_min;
  r.ks_distance = c.ks;
  r.tail = c.tail;
  std::mt19937_64 rng(seed);
  std::vector<double> alphas, resample(values.size());
  for (int b = 0; b < bootstrap; ++b) {
    for (auto& x : resample) x = values[rng() % values.size()];
    const CsnChoice cb = choose(resample);
    if (cb.ok) alphas.push_back(cb.alpha);
  }
  r.bootstrap = int(alphas.size());
  if (alphas.size() < 10) {
    r.message = fmt::format("only {} of {} bootstrap resamples could be fitted{}", alphas.size(),
                            bootstrap, left_out);
    r.lower = r.upper = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  std::sort(alphas.begin(), alphas.end());
  auto quantile = [&](double q) {
    const double pos = q * double(alphas.size() - 1);
    const auto i = std::size_t(pos);
    const double f = pos - double(i);
    return i + 1 < alphas.size() ? (1 - f) * alphas[i] + f * alphas[i + 1] : alphas[i];
  };
  r.lower = quantile(0.5 * (1 - confidence));
  r.upper = quantile(0.5 * (1 + confidence));
  r.converged = true;
  r.message = fmt::format("k_min = {} by the KS distance ({:.4f}); {} of {} values in the tail{}",
                          r.x_min, r.ks_distance, r.tail, r.samples, left_out);
  return r;
}

}  // namespace clinker::kernels
