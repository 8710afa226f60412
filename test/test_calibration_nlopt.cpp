// The recursive log-normal calibration against NLopt (test-only reference): its posterior mean
// is the minimiser of the batch regularised least-squares cost over all hits, and its posterior
// variance the inverse of that cost's curvature.
#include <doctest/doctest.h>

#include <cmath>
#include <nlopt.hpp>
#include <random>
#include <vector>

#include "hitflux/calibration.hpp"

namespace {

struct Batch {
  std::vector<double> log_ratio;  // log d_k - 2 log phi_k
  double noise_variance = 0.0;
  double prior_mean = 0.0;
  double prior_variance = 0.0;
};

// Negative log posterior of log theta, up to a constant: J(x) = sum (y_k - x)^2 / (2 r) +
// (x - m0)^2 / (2 P0).
double batch_cost(unsigned n, const double* x, double* gradient, void* data) {
  const Batch& b = *static_cast<const Batch*>(data);
  double cost = 0.5 * (x[0] - b.prior_mean) * (x[0] - b.prior_mean) / b.prior_variance;
  double slope = (x[0] - b.prior_mean) / b.prior_variance;
  for (const double y : b.log_ratio) {
    cost += 0.5 * (y - x[0]) * (y - x[0]) / b.noise_variance;
    slope += (x[0] - y) / b.noise_variance;
  }
  if (gradient != nullptr && n == 1) gradient[0] = slope;
  return cost;
}

}  // namespace

TEST_CASE("recursive calibration equals NLopt's batch minimiser") {
  hitflux::CalibrationPrior prior;
  prior.nominal = {1.0, 0.6, 9.81};
  hitflux::PlacementCalibration calibration(prior);
  Batch batch;
  batch.noise_variance = prior.travel_log_noise * prior.travel_log_noise;
  batch.prior_mean = std::log(1.0 / (2.0 * 0.6 * 9.81));
  batch.prior_variance =
      std::log(prior.gain_uncertainty_factor) * std::log(prior.gain_uncertainty_factor);

  std::mt19937_64 rng(11);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> flux(0.3, 1.5);
  for (int k = 0; k < 12; ++k) {
    const double phi = flux(rng);
    const double travel = 1.5 * 1.5 * phi * phi / (2.0 * 0.3 * 9.81) * (1.0 + 0.05 * unit(rng));
    REQUIRE(calibration.observe_hit(phi, travel) == hitflux::Status::kOk);
    batch.log_ratio.push_back(std::log(travel) - 2.0 * std::log(phi));

    nlopt::opt opt(nlopt::LD_LBFGS, 1);
    opt.set_min_objective(batch_cost, &batch);
    opt.set_xtol_abs(1e-14);
    opt.set_ftol_rel(1e-16);
    std::vector<double> x{0.0};
    double minimum = 0.0;
    opt.optimize(x, minimum);
    CHECK(calibration.gain().log_mean == doctest::Approx(x[0]).epsilon(1e-9));

    // Curvature of J by a central difference of its gradient: 1 / posterior variance.
    const double step = 1e-3;
    double g_plus = 0.0;
    double g_minus = 0.0;
    double xp = x[0] + step;
    double xm = x[0] - step;
    batch_cost(1, &xp, &g_plus, &batch);
    batch_cost(1, &xm, &g_minus, &batch);
    const double curvature = (g_plus - g_minus) / (2.0 * step);
    CHECK(calibration.gain().log_variance == doctest::Approx(1.0 / curvature).epsilon(1e-9));
  }
}
