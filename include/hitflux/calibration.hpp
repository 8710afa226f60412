// Online calibration of the placement model: after each hit, the observed travel d_k
// of the object and the flux phi_k actually achieved update a belief on the placement gain
// theta = (1 + e)^2 / (2 mu g) of d = theta phi^2 (placement.hpp; eq. 6 and Coulomb sliding), and
// the next hit is planned from it.
//
// Method: a conjugate Bayesian update of a Gaussian belief on log theta (a log-normal belief on
// theta), chosen over recursive least squares on d = theta phi^2 because
//  - the measurement noise of a travel is multiplicative (a few per cent of d), which is additive
//    and homoscedastic in log d = log theta + 2 log phi; RLS on d would weight long hits wrongly;
//  - theta > 0 always holds, however bad the data;
//  - the prior comes straight from the nominal parameters and how far off they may be (e = 0 and
//    mu off by 2 is theta off by a factor of up to 8), and the posterior variance tells how
//    confident the next placement is (one-sigma relative distance error ~ sqrt(var log theta)).
// In one dimension it is the same recursion as RLS with a prior (a scalar Kalman filter on a
// constant), so its estimate equals the batch regularised least-squares one.
//
// When the post-impact object speed v_k is observed too, (1 + e) = v / phi (eq. 6) and
// mu = v^2 / (2 g d) are estimated separately by the same log-space update. theta stays estimated
// from d and phi alone: it is all the planner needs, and fusing it with the (1 + e) and mu
// beliefs would count the travel measurement twice.
//
// After construction everything is noexcept and allocation-free; bad observations are rejected
// with a status and leave every estimate unchanged.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "hitflux/placement.hpp"
#include "hitflux/setup_error.hpp"
#include "hitflux/status.hpp"

namespace hitflux {

/// Gaussian belief N(log_mean, log_variance) on the logarithm of a positive parameter.
struct LogNormalBelief {
  double log_mean = 0.0;      ///< mean of log p (p in its own unit)
  double log_variance = 1.0;  ///< variance of log p, > 0

  /// The median exp(log_mean) of p: the point estimate used for planning.
  [[nodiscard]] double median() const noexcept { return std::exp(log_mean); }
  /// One-sigma relative uncertainty of p, ~ sqrt(var log p) for small values.
  [[nodiscard]] double log_std() const noexcept { return std::sqrt(log_variance); }
};

/// Conjugate update of a belief on log p with an observation y = log p + n, n ~ N(0, r):
/// posterior precision = prior precision + 1 / r, posterior mean = precision-weighted mean.
/// Fails (belief unchanged) on non-finite y or r <= 0.
[[nodiscard]] inline Status update_log_normal(LogNormalBelief& belief, double log_observation,
                                              double noise_variance) noexcept {
  if (!std::isfinite(log_observation) || !std::isfinite(noise_variance)) {
    return Status::kNonFiniteInput;
  }
  if (!(noise_variance > 0.0)) return Status::kInvalidArgument;
  const double gain = belief.log_variance / (belief.log_variance + noise_variance);
  belief.log_mean += gain * (log_observation - belief.log_mean);
  belief.log_variance =
      belief.log_variance * noise_variance / (belief.log_variance + noise_variance);
  return Status::kOk;
}

/// Prior knowledge and noise levels of the calibration.
struct CalibrationPrior {
  SlidingContact nominal{};  ///< nominal (1 + e), mu and g: the prior medians
  /// One-sigma multiplicative uncertainty (> 1) of the prior theta: its log-variance is
  /// log(factor)^2. With 3, prior e = 0 against a true e up to 1 combined with mu off by 2
  /// (theta off by up to 8) lies within two sigma.
  double gain_uncertainty_factor = 3.0;
  double restitution_factor_uncertainty_factor = 1.5;  ///< same, for (1 + e)
  double friction_uncertainty_factor = 2.0;            ///< same, for mu
  /// One-sigma noise of log d of a measured travel (~ relative noise), > 0; it lumps the error of
  /// the reported achieved flux (which counts twice: d ~ phi^2).
  double travel_log_noise = 0.05;
  /// One-sigma noise of log v of a measured post-impact speed (~ relative noise), > 0.
  double speed_log_noise = 0.02;
};

/// Belief on the placement model, updated hit by hit, planning the next hit.
class PlacementCalibration {
 public:
  /// Set-up: validates the prior (throws std::invalid_argument naming the field and value).
  explicit PlacementCalibration(const CalibrationPrior& prior) : prior_(prior) {
    require_positive_finite("nominal.friction_coefficient", prior.nominal.friction_coefficient);
    require_positive_finite("nominal.gravity", prior.nominal.gravity);
    if (!(prior.nominal.restitution_factor >= 1.0 && prior.nominal.restitution_factor <= 2.0)) {
      throw_invalid_argument("CalibrationPrior.nominal.restitution_factor = " +
                             std::to_string(prior.nominal.restitution_factor) +
                             ": must be 1 + e in [1, 2]");
    }
    require_above_one("gain_uncertainty_factor", prior.gain_uncertainty_factor);
    require_above_one("restitution_factor_uncertainty_factor",
                      prior.restitution_factor_uncertainty_factor);
    require_above_one("friction_uncertainty_factor", prior.friction_uncertainty_factor);
    require_positive_finite("travel_log_noise", prior.travel_log_noise);
    require_positive_finite("speed_log_noise", prior.speed_log_noise);
    reset();
  }

  /// Back to the prior.
  void reset() noexcept {
    gain_ = prior_belief(placement_gain(prior_.nominal), prior_.gain_uncertainty_factor);
    restitution_factor_ = prior_belief(prior_.nominal.restitution_factor,
                                       prior_.restitution_factor_uncertainty_factor);
    friction_ =
        prior_belief(prior_.nominal.friction_coefficient, prior_.friction_uncertainty_factor);
    hits_ = 0;
  }

  /// One hit: achieved flux phi (m/s, > 0) and observed travel d (m, > 0). Updates theta with
  /// log d - 2 log phi. Fails (nothing changed) on non-finite or non-positive input.
  [[nodiscard]] Status observe_hit(double achieved_flux, double travel) noexcept {
    const Status s = check_positive(achieved_flux, travel);
    if (failed(s)) return s;
    const double r = prior_.travel_log_noise * prior_.travel_log_noise;
    const Status u = update_log_normal(gain_, std::log(travel) - 2.0 * std::log(achieved_flux), r);
    if (succeeded(u)) ++hits_;
    return u;
  }

  /// One hit with the post-impact object speed v (m/s, > 0) observed too: updates theta as
  /// above, (1 + e) with log v - log phi (eq. 6) and mu with 2 log v - log(2 g d). Fails (nothing
  /// changed) on non-finite or non-positive input.
  [[nodiscard]] Status observe_hit(double achieved_flux, double travel,
                                   double object_speed) noexcept {
    Status s = check_positive(achieved_flux, travel);
    if (succeeded(s)) s = check_positive(object_speed, 1.0);
    if (failed(s)) return s;
    const double rv = prior_.speed_log_noise * prior_.speed_log_noise;
    const double rd = prior_.travel_log_noise * prior_.travel_log_noise;
    const double log_v = std::log(object_speed);
    LogNormalBelief gain = gain_;
    LogNormalBelief restitution_factor = restitution_factor_;
    LogNormalBelief friction = friction_;
    if (failed(update_log_normal(gain, std::log(travel) - 2.0 * std::log(achieved_flux), rd)) ||
        failed(update_log_normal(restitution_factor, log_v - std::log(achieved_flux), rv)) ||
        failed(update_log_normal(friction,
                                 2.0 * log_v - std::log(2.0 * prior_.nominal.gravity * travel),
                                 4.0 * rv + rd))) {
      return Status::kNonFiniteInput;
    }
    gain_ = gain;
    restitution_factor_ = restitution_factor;
    friction_ = friction;
    ++hits_;
    return Status::kOk;
  }

  /// The next hit: flux for a target distance (m, >= 0) from the current median theta, checked
  /// against the achievable flux (m/s; +Inf for no limit). See required_flux.
  [[nodiscard]] FluxRequirement plan(double target_distance,
                                     double achievable_flux) const noexcept {
    return required_flux(target_distance, gain_.median(), achievable_flux);
  }

  /// Distance (m) a hit with flux phi (m/s) is predicted to send the object (median theta).
  [[nodiscard]] double predicted_distance(double flux) const noexcept {
    return gain_.median() * flux * flux;
  }

  [[nodiscard]] const LogNormalBelief& gain() const noexcept { return gain_; }  ///< theta, s^2/m
  [[nodiscard]] const LogNormalBelief& restitution_factor() const noexcept {
    return restitution_factor_;
  }                                                                                     ///< 1 + e
  [[nodiscard]] const LogNormalBelief& friction() const noexcept { return friction_; }  ///< mu
  [[nodiscard]] int hits() const noexcept { return hits_; }  ///< observations accepted

 private:
  static LogNormalBelief prior_belief(double median, double one_sigma_factor) noexcept {
    const double log_factor = std::log(one_sigma_factor);
    return {std::log(median), log_factor * log_factor};
  }
  static Status check_positive(double a, double b) noexcept {
    if (!std::isfinite(a) || !std::isfinite(b)) return Status::kNonFiniteInput;
    if (!(a > 0.0) || !(b > 0.0)) return Status::kInvalidArgument;
    return Status::kOk;
  }
  static void require_positive_finite(const char* field, double value) {
    if (!(std::isfinite(value) && value > 0.0)) {
      throw_invalid_argument(std::string("CalibrationPrior.") + field + " = " +
                             std::to_string(value) + ": must be finite and > 0");
    }
  }
  static void require_above_one(const char* field, double value) {
    if (!(std::isfinite(value) && value > 1.0)) {
      throw_invalid_argument(std::string("CalibrationPrior.") + field + " = " +
                             std::to_string(value) + ": must be finite and > 1");
    }
  }

  CalibrationPrior prior_;
  LogNormalBelief gain_;
  LogNormalBelief restitution_factor_;
  LogNormalBelief friction_;
  int hits_ = 0;
};

}  // namespace hitflux
