// Placement physics (eq. 6 followed by Coulomb sliding), its inversion, the hit geometry and the
// online calibration of the placement gain, against closed forms and a synthetic noisy plant.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "hitflux/calibration.hpp"
#include "hitflux/placement.hpp"
#include "support/allocation_counter.hpp"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The synthetic plant: the forward model with e = 0.5, mu = 0.3, g = 9.81, written out here
// rather than through the library, with 5 % (one-sigma) multiplicative Gaussian noise on d.
struct NoisyPlant {
  static constexpr double kRestitution = 0.5;
  static constexpr double kFriction = 0.3;
  static constexpr double kGravity = 9.81;
  double travel_noise = 0.05;
  static constexpr double kSpeedNoise = 0.02;
  std::mt19937_64 rng{20261215};
  std::normal_distribution<double> unit{0.0, 1.0};

  static double exact_travel(double flux) {
    const double v = (1.0 + kRestitution) * flux;
    return v * v / (2.0 * kFriction * kGravity);
  }

  double speed(double flux) {
    return (1.0 + kRestitution) * flux * (1.0 + kSpeedNoise * unit(rng));
  }
  static double true_gain() {
    return (1.0 + kRestitution) * (1.0 + kRestitution) / (2.0 * kFriction * kGravity);
  }
};

hitflux::CalibrationPrior nominal_prior() {
  hitflux::CalibrationPrior prior;
  prior.nominal.restitution_factor = 1.0;    // e = 0
  prior.nominal.friction_coefficient = 0.6;  // twice the true mu
  prior.nominal.gravity = 9.81;
  return prior;
}

}  // namespace

TEST_CASE("placement: forward model against a hand-computed case and inversion round trip") {
  const hitflux::SlidingContact contact{1.5, 0.3, 9.81};
  // v = 1.5 m/s, d = 2.25 / (2 * 0.3 * 9.81) = 2.25 / 5.886 m.
  CHECK(hitflux::placement_distance(1.0, contact) == doctest::Approx(2.25 / 5.886).epsilon(1e-14));
  CHECK(hitflux::sliding_distance(1.5, 0.3, 9.81) == doctest::Approx(2.25 / 5.886).epsilon(1e-14));
  CHECK(hitflux::placement_gain(contact) == doctest::Approx(2.25 / 5.886).epsilon(1e-14));
  // Flux for 0.5 m: sqrt(2 * 0.3 * 9.81 * 0.5) / 1.5 = sqrt(2.943) / 1.5.
  CHECK(hitflux::flux_for_distance(0.5, contact) ==
        doctest::Approx(std::sqrt(2.943) / 1.5).epsilon(1e-14));

  for (const double e : {0.0, 0.25, 0.5, 1.0}) {
    for (const double mu : {0.05, 0.3, 0.9}) {
      const hitflux::SlidingContact c{1.0 + e, mu, hitflux::kStandardGravity};
      for (const double d : {0.0, 0.01, 0.5, 1.0, 3.0}) {
        const double phi = hitflux::flux_for_distance(d, c);
        CHECK(hitflux::placement_distance(phi, c) == doctest::Approx(d).epsilon(1e-13));
        CHECK(hitflux::flux_for_distance(d, hitflux::placement_gain(c)) ==
              doctest::Approx(phi).epsilon(1e-13));
        const hitflux::FluxRequirement r =
            hitflux::required_flux(d, c, std::numeric_limits<double>::infinity());
        CHECK(r.status == hitflux::Status::kOk);
        CHECK(r.needed_flux == doctest::Approx(phi).epsilon(1e-13));
      }
    }
  }
}

TEST_CASE("placement: infeasible targets are rejected with the needed and achievable flux") {
  const hitflux::SlidingContact contact{1.0, 0.5, 9.81};
  // 2 m needs sqrt(2 * 0.5 * 9.81 * 2) = sqrt(19.62) = 4.42944 m/s.
  const hitflux::FluxRequirement r = hitflux::required_flux(2.0, contact, 3.0);
  CHECK(r.status == hitflux::Status::kTargetOutOfReach);
  CHECK_FALSE(hitflux::succeeded(r.status));
  CHECK(r.needed_flux == doctest::Approx(std::sqrt(19.62)).epsilon(1e-14));
  CHECK(r.achievable_flux == 3.0);
  const std::string text = hitflux::describe(r);
  CHECK(text.find("out of reach") != std::string::npos);
  CHECK(text.find("4.429") != std::string::npos);
  CHECK(text.find("at most 3 m/s") != std::string::npos);
  CHECK(text.find("2 m") != std::string::npos);

  const hitflux::FluxRequirement feasible = hitflux::required_flux(2.0, contact, 4.5);
  CHECK(feasible.status == hitflux::Status::kOk);
  CHECK(hitflux::describe(feasible).find("feasible") != std::string::npos);

  CHECK(hitflux::required_flux(-0.1, contact, 4.0).status == hitflux::Status::kInvalidArgument);
  CHECK(hitflux::required_flux(NAN, contact, 4.0).status == hitflux::Status::kNonFiniteInput);
  CHECK(hitflux::required_flux(1.0, contact, NAN).status == hitflux::Status::kNonFiniteInput);
  CHECK(hitflux::required_flux(1.0, contact, -1.0).status == hitflux::Status::kInvalidArgument);
  CHECK(hitflux::required_flux(1.0, 0.0, 4.0).status == hitflux::Status::kInvalidArgument);
  CHECK(hitflux::required_flux(1.0, hitflux::SlidingContact{2.5, 0.5, 9.81}, 4.0).status ==
        hitflux::Status::kInvalidArgument);
  CHECK(std::isnan(hitflux::required_flux(-0.1, contact, 4.0).needed_flux));
}

TEST_CASE("placement: hit direction, hit point on the far face and travel distance") {
  const Eigen::Vector3d centre(0.6, 0.1, 0.05);
  hitflux::HitGeometry g;

  SUBCASE("target along +x: hit point is centre - half_x h") {
    REQUIRE(hitflux::plan_hit_geometry(centre, Eigen::Vector3d(0.05, 0.05, 0.05),
                                       Eigen::Vector3d(1.6, 0.1, 0.0), g) == hitflux::Status::kOk);
    CHECK((g.direction - Eigen::Vector3d(1, 0, 0)).norm() < 1e-15);
    CHECK((g.hit_point - Eigen::Vector3d(0.55, 0.1, 0.05)).norm() < 1e-15);
    CHECK(g.travel_distance == doctest::Approx(1.0).epsilon(1e-14));
  }
  SUBCASE("oblique target: the point lies on the face the ray leaves through") {
    // h = (-3, 4, 0) / 5 over a 0.5 m horizontal distance; half-sizes 0.1 x 0.05: the ray along
    // -h = (0.6, -0.8) leaves through the -y face after 0.05 / 0.8 = 0.0625 m.
    const Eigen::Vector3d target = centre + Eigen::Vector3d(-0.3, 0.4, 0.7);
    REQUIRE(hitflux::plan_hit_geometry(centre, Eigen::Vector3d(0.1, 0.05, 0.03), target, g) ==
            hitflux::Status::kOk);
    CHECK((g.direction - Eigen::Vector3d(-0.6, 0.8, 0.0)).norm() < 1e-15);
    CHECK(g.travel_distance == doctest::Approx(0.5).epsilon(1e-14));
    CHECK((g.hit_point - Eigen::Vector3d(0.6 + 0.0375, 0.1 - 0.05, 0.05)).norm() < 1e-15);
  }
  SUBCASE("a box turned to face the target is hit on a face normal") {
    const Eigen::Vector3d target = centre + Eigen::Vector3d(-0.3, 0.4, 0.0);
    REQUIRE(hitflux::plan_hit_geometry(centre, Eigen::Vector3d(0.1, 0.05, 0.03),
                                       std::atan2(0.8, -0.6), target, g) == hitflux::Status::kOk);
    CHECK((g.hit_point - (centre - 0.1 * Eigen::Vector3d(-0.6, 0.8, 0.0))).norm() < 1e-15);
    CHECK((g.face_normal - Eigen::Vector3d(-0.6, 0.8, 0.0)).norm() < 1e-15);
    CHECK(g.face_normal_angle < 1e-7);
  }
  SUBCASE("a box turned by 30 degrees is struck 60 degrees off its face normal") {
    // h = +x in box axes is (cos 30, -sin 30): the ray along -h leaves through the box's +y face
    // (0.05 / 0.5 = 0.1 m < 0.1 / 0.866 m), whose inward normal is (sin 30, -cos 30).
    REQUIRE(hitflux::plan_hit_geometry(
                centre, Eigen::Vector3d(0.1, 0.05, 0.03), std::numbers::pi / 6.0,
                centre + Eigen::Vector3d(1.0, 0.0, 0.0), g) == hitflux::Status::kOk);
    CHECK((g.hit_point - (centre - Eigen::Vector3d(0.1, 0.0, 0.0))).norm() < 1e-15);
    CHECK((g.face_normal - Eigen::Vector3d(0.5, -std::sqrt(0.75), 0.0)).norm() < 1e-15);
    CHECK(g.face_normal_angle == doctest::Approx(std::numbers::pi / 3.0).epsilon(1e-12));
  }
  SUBCASE("bad input leaves the result unchanged") {
    g.travel_distance = 42.0;
    CHECK(hitflux::plan_hit_geometry(centre, Eigen::Vector3d(0.05, 0.05, 0.05), NAN,
                                     Eigen::Vector3d(1.6, 0.1, 0.0),
                                     g) == hitflux::Status::kNonFiniteInput);
    CHECK(hitflux::plan_hit_geometry(centre, Eigen::Vector3d(0.05, 0.05, 0.05),
                                     Eigen::Vector3d(0.6, 0.1, 0.9), g) ==
          hitflux::Status::kInvalidArgument);  // directly above: no horizontal direction
    CHECK(hitflux::plan_hit_geometry(centre, Eigen::Vector3d(0.05, 0.0, 0.05),
                                     Eigen::Vector3d(1.6, 0.1, 0.0),
                                     g) == hitflux::Status::kInvalidArgument);
    CHECK(hitflux::plan_hit_geometry(centre, Eigen::Vector3d(0.05, 0.05, 0.05),
                                     Eigen::Vector3d(NAN, 0.1, 0.0),
                                     g) == hitflux::Status::kNonFiniteInput);
    CHECK(g.travel_distance == 42.0);
  }
}

TEST_CASE("calibration: the recursive update equals the closed-form batch posterior") {
  // Gaussian prior N(m0, P0) on log theta and n observations y_k with variance r: the batch
  // posterior has precision 1/P0 + n/r and mean (m0/P0 + sum y_k / r) / precision.
  hitflux::LogNormalBelief b{0.3, 0.8};
  const std::array<double, 5> y{1.2, 0.9, 1.1, 1.05, 0.97};
  const double r = 0.01;
  double sum = 0.0;
  for (const double yk : y) {
    REQUIRE(hitflux::update_log_normal(b, yk, r) == hitflux::Status::kOk);
    sum += yk;
  }
  const double precision = 1.0 / 0.8 + 5.0 / r;
  CHECK(b.log_variance == doctest::Approx(1.0 / precision).epsilon(1e-13));
  CHECK(b.log_mean == doctest::Approx((0.3 / 0.8 + sum / r) / precision).epsilon(1e-13));
}

// Each target: a fresh calibration from the prior, then 5 hits at it, each planned from the
// hits before. The plant's noise sets a floor no planner can beat: an oracle that knows theta
// lands at d* (1 + noise), so its error with the same noise draw is d* |noise|.
void placement_campaign(double travel_noise, std::array<double, 5>& median_realised,
                        std::array<double, 5>& median_planning,
                        std::array<double, 5>& median_oracle) {
  NoisyPlant plant;
  plant.travel_noise = travel_noise;
  std::mt19937_64 target_rng(7);
  std::uniform_real_distribution<double> target_distance(0.5, 1.0);
  constexpr int kHits = 5;
  constexpr int kTargets = 20;
  std::array<std::vector<double>, kHits> realised_error;  // |d_k - d*| of hit k
  std::array<std::vector<double>, kHits> planning_error;  // |E[d_k] - d*|, noise-free plant
  std::array<std::vector<double>, kHits> oracle_error;    // d* |noise_k|
  const double inf = std::numeric_limits<double>::infinity();
  hitflux::CalibrationPrior prior = nominal_prior();
  prior.travel_log_noise = travel_noise;
  for (int t = 0; t < kTargets; ++t) {
    const double target = target_distance(target_rng);
    hitflux::PlacementCalibration calibration(prior);
    for (int k = 0; k < kHits; ++k) {
      const hitflux::FluxRequirement plan = calibration.plan(target, inf);
      REQUIRE(plan.status == hitflux::Status::kOk);
      const double noise = plant.travel_noise * plant.unit(plant.rng);
      const double travel = NoisyPlant::exact_travel(plan.needed_flux) * (1.0 + noise);
      realised_error[k].push_back(std::fabs(travel - target));
      planning_error[k].push_back(std::fabs(NoisyPlant::exact_travel(plan.needed_flux) - target));
      oracle_error[k].push_back(target * std::fabs(noise));
      REQUIRE(calibration.observe_hit(plan.needed_flux, travel) == hitflux::Status::kOk);
    }
  }
  for (int k = 0; k < kHits; ++k) {
    median_realised[k] = median(realised_error[k]);
    median_planning[k] = median(planning_error[k]);
    median_oracle[k] = median(oracle_error[k]);
    MESSAGE("noise " << travel_noise << ", hit " << k + 1 << ": median placement error "
                     << median_realised[k] << " m (oracle " << median_oracle[k]
                     << " m), median planning error " << median_planning[k] << " m");
  }
}

TEST_CASE("calibration: placement error over 20 targets with a noisy plant, prior e = 0, 2 mu") {
  std::array<double, 5> realised{};
  std::array<double, 5> planning{};
  std::array<double, 5> oracle{};
  SUBCASE("5 % travel noise") {
    placement_campaign(0.05, realised, planning, oracle);
    // The prior plans with theta 4.5 times too small: the first hit overshoots by ~3.5 d*.
    CHECK(planning[0] > 1.5);
    // The plan made after 3 hits (4th hit) is within 3 cm of the target (median).
    CHECK(planning[3] < 0.03);
    CHECK(planning[4] < 0.03);
    // What lands is the plan plus the plant's noise: within 2 cm of the oracle's floor.
    for (int k = 2; k < 5; ++k) CHECK(realised[k] < oracle[k] + 0.02);
  }
  SUBCASE("2 % travel noise: the third hit lands within 3 cm (median)") {
    placement_campaign(0.02, realised, planning, oracle);
    CHECK(planning[0] > 1.5);
    for (int k = 2; k < 5; ++k) {
      CHECK(realised[k] < 0.03);
      CHECK(planning[k] < 0.015);
    }
  }
}

TEST_CASE("calibration: estimates approach the truth as hits accumulate") {
  NoisyPlant plant;
  hitflux::PlacementCalibration calibration(nominal_prior());
  const double true_log_gain = std::log(NoisyPlant::true_gain());
  std::vector<double> gain_error;
  std::vector<double> gain_variance;
  for (int k = 0; k < 200; ++k) {
    const double flux = 0.5 + 0.005 * k;
    const double v = plant.speed(flux);
    // The travel follows from the noisy speed, then carries its own measurement noise.
    const double travel = v * v / (2.0 * NoisyPlant::kFriction * NoisyPlant::kGravity) *
                          (1.0 + plant.travel_noise * plant.unit(plant.rng));
    REQUIRE(calibration.observe_hit(flux, travel, v) == hitflux::Status::kOk);
    gain_error.push_back(std::fabs(calibration.gain().log_mean - true_log_gain));
    gain_variance.push_back(calibration.gain().log_variance);
  }
  CHECK(calibration.hits() == 200);
  for (std::size_t k = 1; k < gain_variance.size(); ++k)
    CHECK(gain_variance[k] < gain_variance[k - 1]);
  // log theta error after 1, 10 and 200 hits: shrinks roughly like 0.05 / sqrt(n) (plus the
  // speed noise on d).
  MESSAGE("|log theta error| after 1, 10, 200 hits: " << gain_error[0] << ", " << gain_error[9]
                                                      << ", " << gain_error[199]);
  CHECK(gain_error[9] < 0.06);
  CHECK(gain_error[199] < 0.015);
  CHECK(calibration.restitution_factor().median() == doctest::Approx(1.5).epsilon(0.01));
  CHECK(calibration.friction().median() == doctest::Approx(0.3).epsilon(0.03));
  CHECK(calibration.gain().log_std() < 0.005);
}

TEST_CASE("calibration: bad observations are rejected and change nothing") {
  hitflux::PlacementCalibration calibration(nominal_prior());
  REQUIRE(calibration.observe_hit(0.8, 0.6, 1.2) == hitflux::Status::kOk);
  const hitflux::LogNormalBelief g = calibration.gain();
  const hitflux::LogNormalBelief e = calibration.restitution_factor();
  const hitflux::LogNormalBelief mu = calibration.friction();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(calibration.observe_hit(0.8, -0.1) == hitflux::Status::kInvalidArgument);
  CHECK(calibration.observe_hit(0.8, 0.0) == hitflux::Status::kInvalidArgument);
  CHECK(calibration.observe_hit(0.0, 0.5) == hitflux::Status::kInvalidArgument);
  CHECK(calibration.observe_hit(NAN, 0.5) == hitflux::Status::kNonFiniteInput);
  CHECK(calibration.observe_hit(0.8, NAN) == hitflux::Status::kNonFiniteInput);
  CHECK(calibration.observe_hit(0.8, inf) == hitflux::Status::kNonFiniteInput);
  CHECK(calibration.observe_hit(0.8, 0.5, NAN) == hitflux::Status::kNonFiniteInput);
  CHECK(calibration.observe_hit(0.8, 0.5, -1.0) == hitflux::Status::kInvalidArgument);
  CHECK(calibration.observe_hit(0.8, -0.5, 1.0) == hitflux::Status::kInvalidArgument);
  CHECK(calibration.hits() == 1);
  CHECK(calibration.gain().log_mean == g.log_mean);
  CHECK(calibration.gain().log_variance == g.log_variance);
  CHECK(calibration.restitution_factor().log_mean == e.log_mean);
  CHECK(calibration.restitution_factor().log_variance == e.log_variance);
  CHECK(calibration.friction().log_mean == mu.log_mean);
  CHECK(calibration.friction().log_variance == mu.log_variance);
  CHECK(calibration.plan(-1.0, 2.0).status == hitflux::Status::kInvalidArgument);

  hitflux::LogNormalBelief b{0.1, 0.2};
  CHECK(hitflux::update_log_normal(b, NAN, 0.01) == hitflux::Status::kNonFiniteInput);
  CHECK(hitflux::update_log_normal(b, 0.5, 0.0) == hitflux::Status::kInvalidArgument);
  CHECK(b.log_mean == 0.1);
  CHECK(b.log_variance == 0.2);
}

TEST_CASE("calibration: an invalid prior is rejected naming the field and value") {
  hitflux::CalibrationPrior prior = nominal_prior();
  prior.nominal.friction_coefficient = -0.2;
  CHECK_THROWS_WITH_AS(hitflux::PlacementCalibration{prior},
                       doctest::Contains("nominal.friction_coefficient = -0.2"),
                       std::invalid_argument);
  prior = nominal_prior();
  prior.gain_uncertainty_factor = 0.5;
  CHECK_THROWS_WITH_AS(hitflux::PlacementCalibration{prior},
                       doctest::Contains("gain_uncertainty_factor = 0.5"), std::invalid_argument);
  prior = nominal_prior();
  prior.nominal.restitution_factor = 0.5;
  CHECK_THROWS_WITH_AS(hitflux::PlacementCalibration{prior},
                       doctest::Contains("restitution_factor = 0.5"), std::invalid_argument);
}

TEST_CASE("calibration and planning perform no heap allocation after construction") {
  hitflux::PlacementCalibration calibration(nominal_prior());
  const Eigen::Vector3d centre(0.6, 0.1, 0.05);
  const Eigen::Vector3d half(0.05, 0.05, 0.05);
  hitflux::HitGeometry geometry;
  int failures = 0;
  double sink = 0.0;
  const long before = hitflux::test::allocation_count();
  for (int k = 0; k < 1000; ++k) {
    const double target = 0.5 + 0.0005 * k;
    const hitflux::FluxRequirement plan = calibration.plan(target, 5.0);
    failures += plan.status != hitflux::Status::kOk;
    failures += calibration.observe_hit(plan.needed_flux, 1.01 * target) != hitflux::Status::kOk;
    failures += calibration.observe_hit(plan.needed_flux, target, 1.5 * plan.needed_flux) !=
                hitflux::Status::kOk;
    failures += calibration.observe_hit(NAN, target) == hitflux::Status::kOk;
    failures += hitflux::plan_hit_geometry(centre, half, Eigen::Vector3d(1.0 + target, 0.3, 0.0),
                                           geometry) != hitflux::Status::kOk;
    sink +=
        hitflux::required_flux(target, hitflux::SlidingContact{1.5, 0.3, 9.81}, 2.0).needed_flux +
        geometry.hit_point.x();
  }
  const long after = hitflux::test::allocation_count();
  CHECK(failures == 0);
  CHECK(std::isfinite(sink));
  CHECK(after == before);
  // The counter itself counts.
  const std::string allocating(100, 'x');
  CHECK(hitflux::test::allocation_count() > after);
}
