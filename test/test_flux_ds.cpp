// Impact relations (eqs. 6, 7, 22, 30, 32, 33, 37-39) and the hitting DS
// (eqs. 8, 9, 34) against hand-derived cases and a simulated flow.
#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <random>
#include <utility>

#include "hitflux/feasibility.hpp"
#include "hitflux/flux.hpp"
#include "hitflux/hitting_ds.hpp"
#include "hitflux/robots/iiwa7.hpp"

TEST_CASE("directional flux, the speed that gives it, and the restitution scaling") {
  // lambda_h = 6 kg, box 2 kg: phi = 6 / 8 |v|.
  CHECK(hitflux::hitting_flux(6.0, 2.0, 1.2) == doctest::Approx(0.9).epsilon(1e-15));
  CHECK(hitflux::hitting_speed_for_flux(6.0, 2.0, 0.9) == doctest::Approx(1.2).epsilon(1e-15));
  CHECK(hitflux::post_impact_object_speed(0.6, 0.5) == doctest::Approx(0.9).epsilon(1e-15));
  // A massless object leaves at the end-effector speed times (1 + e).
  CHECK(hitflux::hitting_flux(6.0, 0.0, 0.7) == doctest::Approx(0.7).epsilon(1e-15));
}

TEST_CASE("flux vector conserves momentum and reduces to eq. 6 along an eigenvector") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int t = 0; t < 500; ++t) {
    Eigen::Matrix3d X;
    for (int i = 0; i < 9; ++i) X(i) = u(rng);
    const Eigen::Matrix3d Lambda = X * X.transpose() + 0.5 * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d h = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const double m = 0.1 + 2.0 * (u(rng) + 1.0);
    const double e = 0.5 * (u(rng) + 1.0);
    const Eigen::Vector3d v = Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d vo = hitflux::hitting_flux_vector(Lambda, m, h, e, v);
    // Restitution along h (eq. 29) gives the arm's post-impact velocity; then
    // momentum (eq. 27) must balance.
    const Eigen::Vector3d ve_after = vo - hitflux::restitution_projection(h, e) * v;
    CHECK((Lambda * v - Lambda * ve_after - m * vo).norm() <
          1e-12 * (1.0 + Lambda.norm() * v.norm()));

    // Along an eigenvector of Lambda the vector relation is eq. 6 exactly.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Lambda);
    const Eigen::Vector3d hk = eig.eigenvectors().col(t % 3);
    const double lambda = eig.eigenvalues()(t % 3);
    const Eigen::Vector3d along = hitflux::hitting_flux_vector(Lambda, m, hk, e, 0.8 * hk);
    const double expected =
        hitflux::post_impact_object_speed(hitflux::hitting_flux(lambda, m, 0.8), e);
    CHECK((along - expected * hk).norm() < 1e-12);
  }
}

TEST_CASE("eq. 39 at the lambda_h + m_o that the theoretical columns of Tables VI, VII imply") {
  // Table VI: m_o = 0.4 kg; the theoretical errors -0.016, -0.008, 0.008, 0.016
  // for m_k = 0.32, 0.36, 0.44, 0.48 correspond to lambda_h + m_o = 5 kg.
  const double lambda_vi = 4.6;
  CHECK(hitflux::relative_speed_error_from_mass_error(lambda_vi, 0.4, 0.32) ==
        doctest::Approx(-0.016));
  CHECK(hitflux::relative_speed_error_from_mass_error(lambda_vi, 0.4, 0.36) ==
        doctest::Approx(-0.008));
  CHECK(hitflux::relative_speed_error_from_mass_error(lambda_vi, 0.4, 0.44) ==
        doctest::Approx(0.008));
  CHECK(hitflux::relative_speed_error_from_mass_error(lambda_vi, 0.4, 0.48) ==
        doctest::Approx(0.016));
  // Eq. 37 against eq. 38: the speed error over phi is the relative error.
  const double phi = 0.85;
  const double v = hitflux::object_speed_with_mass_error(lambda_vi, 0.4, 0.48, phi);
  CHECK((v - phi) / phi == doctest::Approx(0.016));
  // Table VII: m_o = 2.0 kg, m_k = 1.6 -> -0.06 (lambda_h + m_o = 6.67 kg).
  CHECK(hitflux::relative_speed_error_from_mass_error(14.0 / 3.0, 2.0, 1.6) ==
        doctest::Approx(-0.06));
}

TEST_CASE(
    "Tables VI, VII: the iiwa7 model's lambda_h reproduces eq. 39's column at the tables' flux") {
  // Tables VI and VII are from the real iiwa 7 (Section IX); the paper prints neither the hit
  // point nor the configuration, so the model cannot give one lambda_h for them. Along the
  // self-motion manifold at the paper's hit point and direction (Section VIII-B: x* = (0.5, 0.3,
  // 0.3) m, h = +x), walked by the null-space ascent of lambda_h (eq. 17) from an elbow-up start,
  // the model gives lambda_h(q) and, from the joint velocity limits, the largest flux of eq. 7 at
  // q. A configuration reproduces a printed theoretical error when dm / (lambda_h(q) + m_o) rounds
  // to it (3 decimals in Table VI, 2 in Table VII: within half a unit of the last digit). The walk
  // runs from 1.1 to 11.8 kg, so it meets such configurations (lambda_h 4.45 to 4.76 kg) by
  // continuity; what the model decides is whether the arm, in them, can reach the tables' fluxes
  // (0.85 m/s with the 0.4 kg box, 0.48 m/s with the 2.0 kg one) within its joint velocity limits.
  using Iiwa7 = hitflux::robots::iiwa7::Robot;
  const hitflux::Model<Iiwa7> model;
  hitflux::Data<Iiwa7> data(model);
  const Eigen::Vector3d x_star(0.5, 0.3, 0.3);
  const Eigen::Vector3d h = Eigen::Vector3d::UnitX();
  struct Row {
    double true_mass, known_mass, printed, half_unit;
  };
  const Row rows[] = {{0.4, 0.32, -0.016, 5e-4}, {0.4, 0.36, -0.008, 5e-4},
                      {0.4, 0.44, 0.008, 5e-4},  {0.4, 0.48, 0.016, 5e-4},
                      {2.0, 1.6, -0.06, 5e-3},   {2.0, 1.8, -0.03, 5e-3},
                      {2.0, 2.2, 0.03, 5e-3},    {2.0, 2.4, 0.06, 5e-3}};
  hitflux::FeasibilityOptions options;
  options.impact_inertia = hitflux::ImpactInertia::kDirectionalInertia;
  const Iiwa7::JointVector lo = -model.velocity_limits(), hi = model.velocity_limits();
  Iiwa7::JointVector start;
  start << -0.6, 0.5, 0.0, -1.9, 0.0, 0.6, 0.0;
  REQUIRE(hitflux::solve_position(model, x_star, 500, 1e-9, 1e-3, start) == hitflux::Status::kOk);
  int matching = 0;
  double lambda_low = INFINITY, lambda_high = 0.0, lambda_min = INFINITY, lambda_max = 0.0;
  for (int iterations = 0; iterations <= 60; ++iterations) {
    Iiwa7::JointVector q = start;
    options.refine_iterations = iterations;
    const hitflux::Status walked =
        hitflux::refine_impact_inertia(model, data, x_star, h, options, q);
    REQUIRE((walked == hitflux::Status::kOk || walked == hitflux::Status::kIterationLimit));
    hitflux::FluxCapacity<7> light, heavy;
    REQUIRE(hitflux::max_flux(model, data, q, h, 0.4, options.impact_inertia, lo, hi, light) ==
            hitflux::Status::kOk);
    REQUIRE(hitflux::max_flux(model, data, q, h, 2.0, options.impact_inertia, lo, hi, heavy) ==
            hitflux::Status::kOk);
    const double lambda = light.directional_inertia;
    lambda_min = std::fmin(lambda_min, lambda);
    lambda_max = std::fmax(lambda_max, lambda);
    bool reproduces = true;
    for (const Row& r : rows) {
      const double theory =
          hitflux::relative_speed_error_from_mass_error(lambda, r.true_mass, r.known_mass);
      reproduces = reproduces && std::fabs(theory - r.printed) <= r.half_unit;
    }
    if (!reproduces) continue;
    ++matching;
    lambda_low = std::fmin(lambda_low, lambda);
    lambda_high = std::fmax(lambda_high, lambda);
    CAPTURE(lambda);
    CHECK(light.flux >= 0.85);
    CHECK(heavy.flux >= 0.48);
    MESSAGE("lambda_h " << lambda << " kg (m_h " << light.effective_mass
                        << " kg): largest flux 0.4 kg " << light.flux << " m/s, 2.0 kg "
                        << heavy.flux << " m/s");
  }
  MESSAGE("walk: lambda_h " << lambda_min << " to " << lambda_max << " kg; " << matching
                            << " configurations reproduce Tables VI and VII, lambda_h "
                            << lambda_low << " to " << lambda_high << " kg");
  CHECK(matching >= 1);
  CHECK(lambda_min < 2.0);
  CHECK(lambda_max > 10.0);
}

TEST_CASE("virtual end effector is the projection on the hitting line") {
  hitflux::HittingDs ds;
  ds.target = Eigen::Vector3d(0.5, 0.3, 0.3);
  ds.hitting_velocity = Eigen::Vector3d(0.8, 0.0, 0.0);
  const Eigen::Vector3d x(0.1, -0.2, 0.6);
  CHECK((hitflux::virtual_end_effector(ds, x) - Eigen::Vector3d(0.1, 0.3, 0.3)).norm() < 1e-15);
  // On the line the DS is the constant flow at the hitting velocity.
  CHECK((hitflux::hitting_ds_velocity(ds, Eigen::Vector3d(0.2, 0.3, 0.3)) - ds.hitting_velocity)
            .norm() < 1e-12);
  CHECK(hitflux::hitting_weight(ds, Eigen::Vector3d(0.2, 0.3, 0.3)) ==
        doctest::Approx(1.0).epsilon(1e-12));
}

TEST_CASE("eq. 34: from the paper's start region the DS aligns and hits at the desired velocity") {
  // Box at x* = (0.5, y, z), hitting along +x; end effector starts at x = -0.2
  // (the paper's Section VIII-B2 regions).
  const double tolerance = 0.005;
  const double k = 6.0;
  int trajectories = 0;
  for (double ys = -0.4; ys <= 0.41; ys += 0.2) {
    for (double zs = 0.2; zs <= 0.61; zs += 0.2) {
      for (const double yt : {-0.3, 0.3}) {
        hitflux::HittingDs ds;
        ds.target = Eigen::Vector3d(0.5, yt, 0.4);
        ds.hitting_velocity = Eigen::Vector3d(0.9, 0.0, 0.0);
        ds.gain = -k * Eigen::Matrix3d::Identity();
        const Eigen::Vector3d start(-0.2, ys, zs);
        const double along = (ds.target - start).x();
        const double across = (start - hitflux::virtual_end_effector(ds, start)).norm();
        const double bound = hitflux::max_sigma_for_alignment(along, across, 0.9, k, tolerance);
        REQUIRE(bound > 0.0);
        ds.sigma = 0.9 * bound;
        REQUIRE(hitflux::aligns_before_target(ds, start, tolerance));
        // Integrate x' = f(x) until the end effector reaches the target plane.
        Eigen::Vector3d x = start;
        const double dt = 1e-4;
        double t = 0.0;
        while (x.x() < ds.target.x() && t < 20.0) {
          x += dt * hitflux::hitting_ds_velocity(ds, x);
          t += dt;
        }
        REQUIRE(t < 20.0);
        CHECK((x - ds.target).norm() < tolerance + 1e-3);
        // Inside the tube the distance to the line decays only algebraically
        // (d' ~ -k d^2 / sigma^2 as alpha -> 1), so the DS arrives with alpha a
        // little below 1: the velocity is the hitting velocity to within 20 %.
        // (Reaching it exactly is the controller's job.)
        const Eigen::Vector3d v = hitflux::hitting_ds_velocity(ds, x);
        CHECK(hitflux::hitting_weight(ds, x) > 0.8);
        CHECK((v - ds.hitting_velocity).norm() < 0.2 * ds.hitting_velocity.norm());
        ++trajectories;
      }
    }
  }
  CHECK(trajectories == 30);
}

TEST_CASE("eq. 34 bound: monotone and edge cases") {
  const double b1 = hitflux::max_sigma_for_alignment(0.7, 0.3, 0.9, 6.0, 0.005);
  const double b2 = hitflux::max_sigma_for_alignment(0.7, 0.3, 1.8, 6.0, 0.005);
  const double b3 = hitflux::max_sigma_for_alignment(1.4, 0.3, 0.9, 6.0, 0.005);
  CHECK(b2 < b1);  // faster hitting leaves less time to align
  CHECK(b3 > b1);  // a longer run-up allows a wider sigma
  CHECK(std::isinf(hitflux::max_sigma_for_alignment(0.7, 0.001, 0.9, 6.0, 0.005)));
  CHECK(std::isnan(hitflux::max_sigma_for_alignment(-0.1, 0.3, 0.9, 6.0, 0.005)));
  hitflux::HittingDs ds;
  ds.target = Eigen::Vector3d(0.5, 0.0, 0.0);
  ds.sigma = 10.0;  // far too wide
  CHECK(!hitflux::aligns_before_target(ds, Eigen::Vector3d(-0.2, 0.3, 0.0), 0.005));
  CHECK(!hitflux::aligns_before_target(ds, Eigen::Vector3d(0.7, 0.3, 0.0),
                                       0.005));  // past the target
}

TEST_CASE("exact-speed DS: from the paper's start region it hits at exactly the hitting speed") {
  const double k = 6.0;
  const double tube = 0.001;
  int aligned = 0, predicted = 0;
  for (double ys = -0.4; ys <= 0.41; ys += 0.1) {
    for (double zs = 0.2; zs <= 0.61; zs += 0.1) {
      for (const double yt : {-0.4, -0.2, 0.2, 0.4}) {
        hitflux::HittingDs ds;
        ds.form = hitflux::HittingDsForm::kExactSpeed;
        ds.tube = tube;
        ds.sigma = 0.05;
        ds.target = Eigen::Vector3d(0.5, yt, 0.4);
        ds.hitting_velocity = Eigen::Vector3d(0.7, 0.0, 0.0);
        ds.gain = -k * Eigen::Matrix3d::Identity();
        const Eigen::Vector3d start(-0.2, ys, zs);
        const bool promise = hitflux::aligns_before_target(ds, start, tube);
        Eigen::Vector3d x = start;
        const double dt = 1e-4;
        for (double t = 0.0; x.x() < ds.target.x() && t < 20.0; t += dt) {
          x += dt * hitflux::hitting_ds_velocity(ds, x);
        }
        const double offset = hitflux::distance_to_hitting_line(ds, x);
        const Eigen::Vector3d v = hitflux::hitting_ds_velocity(ds, x);
        if (offset <= tube) {
          ++aligned;
          // Inside the tube the speed along the line is exactly |v*|.
          CHECK(v.x() == doctest::Approx(0.7).epsilon(1e-12));
          CHECK((x - ds.target).norm() < tube + 0.7 * dt);
        }
        if (promise) {
          ++predicted;
          CHECK(offset <= tube);
        }
      }
    }
  }
  MESSAGE("exact-speed DS: " << aligned << " of 180 starts aligned, " << predicted
                             << " guaranteed by aligns_before_target");
  CHECK(predicted > 150);
  CHECK(aligned >= predicted);
}

TEST_CASE("constant-speed DS: eq. 8 rescaled to |v*|, by hand at a point off the line") {
  static_assert(noexcept(hitflux::hitting_ds_velocity(std::declval<const hitflux::HittingDs&>(),
                                                      std::declval<const Eigen::Vector3d&>())));
  hitflux::HittingDs ds;
  ds.form = hitflux::HittingDsForm::kConstantSpeed;
  ds.target = Eigen::Vector3d(0.5, 0.3, 0.3);
  ds.hitting_velocity = Eigen::Vector3d(0.8, 0.0, 0.0);
  ds.gain = -6.0 * Eigen::Matrix3d::Identity();
  ds.sigma = 0.1;
  // x 0.02 m off the line in +y: x_v = (0.1, 0.3, 0.3), alpha = exp(-0.02 / 0.01) = e^-2,
  // eq. 8 gives g = (0.8 e^-2, -(1 - e^-2) 6 0.02, 0), and f = 0.8 g / |g|.
  const double alpha = std::exp(-2.0);
  const double gx = 0.8 * alpha, gy = -(1.0 - alpha) * 0.12;
  const double g = std::sqrt(gx * gx + gy * gy);
  const Eigen::Vector3d f = hitflux::hitting_ds_velocity(ds, Eigen::Vector3d(0.1, 0.32, 0.3));
  CHECK(f.x() == doctest::Approx(0.8 * gx / g).epsilon(1e-14));
  CHECK(f.y() == doctest::Approx(0.8 * gy / g).epsilon(1e-14));
  CHECK(f.z() == 0.0);
  CHECK(f.norm() == doctest::Approx(0.8).epsilon(1e-14));
  // The same point under eq. 8 as printed: the direction is the same, the speed |g|.
  ds.form = hitflux::HittingDsForm::kPaper;
  const Eigen::Vector3d printed = hitflux::hitting_ds_velocity(ds, Eigen::Vector3d(0.1, 0.32, 0.3));
  CHECK(printed.norm() == doctest::Approx(g).epsilon(1e-14));
  CHECK((printed / g - f / 0.8).norm() < 1e-14);
  ds.form = hitflux::HittingDsForm::kConstantSpeed;
  // On the line eq. 8 is v* already.
  CHECK((hitflux::hitting_ds_velocity(ds, Eigen::Vector3d(0.2, 0.3, 0.3)) - ds.hitting_velocity)
            .norm() < 1e-15);
  // Where eq. 8 vanishes (alpha underflows to 0 far from the line, no converging gain) the
  // flow is v*, not 0 / 0.
  ds.gain.setZero();
  ds.sigma = 0.01;
  const Eigen::Vector3d far = hitflux::hitting_ds_velocity(ds, Eigen::Vector3d(0.1, 1.3, 0.3));
  CHECK(far.allFinite());
  CHECK((far - ds.hitting_velocity).norm() == 0.0);
}

TEST_CASE("constant-speed DS: eq. 8's stream line, run at |v*|, arriving in l / |v*|") {
  // Stepping both flows by the same arc length traces the same path (a positive
  // rescaling of time does not change stream lines); the constant-speed form
  // covers each step ds in ds / |v*|.
  hitflux::HittingDs printed;
  printed.target = Eigen::Vector3d(0.5, 0.3, 0.4);
  printed.hitting_velocity = Eigen::Vector3d(0.9, 0.0, 0.0);
  printed.gain = -6.0 * Eigen::Matrix3d::Identity();
  printed.sigma = 0.05;  // below the eq. 34 bound (0.087 sqrt(m)) for 5 mm from this start
  hitflux::HittingDs rescaled = printed;
  rescaled.form = hitflux::HittingDsForm::kConstantSpeed;
  const double step = 1e-4;  // m of arc length
  Eigen::Vector3d a(-0.2, -0.1, 0.5), b = a;
  double length = 0.0, time = 0.0;
  while (a.x() < printed.target.x()) {
    const Eigen::Vector3d fa = hitflux::hitting_ds_velocity(printed, a);
    const Eigen::Vector3d fb = hitflux::hitting_ds_velocity(rescaled, b);
    a += step * fa.normalized();
    b += (step / fb.norm()) * fb;
    time += step / fb.norm();
    length += step;
  }
  CHECK((a - b).norm() < 1e-12);
  CHECK(time == doctest::Approx(length / 0.9).epsilon(1e-12));
  CHECK(hitflux::distance_to_hitting_line(rescaled, b) < 0.005);
}

TEST_CASE("exact-speed DS: a start too close to the target is reported as not aligning") {
  hitflux::HittingDs ds;
  ds.form = hitflux::HittingDsForm::kExactSpeed;
  ds.target = Eigen::Vector3d(0.5, 0.0, 0.4);
  ds.hitting_velocity = Eigen::Vector3d(1.5, 0.0, 0.0);
  ds.gain = -6.0 * Eigen::Matrix3d::Identity();
  ds.sigma = 1.0;  // alpha ~ 1 everywhere: the run-up is covered at full speed
  const Eigen::Vector3d start(0.3, 0.3, 0.4);
  CHECK(!hitflux::aligns_before_target(ds, start, ds.tube));
  Eigen::Vector3d x = start;
  for (double t = 0.0; x.x() < ds.target.x() && t < 20.0; t += 1e-4) {
    x += 1e-4 * hitflux::hitting_ds_velocity(ds, x);
  }
  CHECK(hitflux::distance_to_hitting_line(ds, x) > ds.tube);
}

TEST_CASE("linear DS follows the closed-form exponential; post-impact DS is speed-capped") {
  hitflux::LinearDs ds;
  ds.target = Eigen::Vector3d(0.4, -0.1, 0.3);
  ds.gain = Eigen::Vector3d(-2.0, -5.0, -9.0).asDiagonal();
  const Eigen::Vector3d x0(0.1, 0.2, 0.6);
  Eigen::Vector3d x = x0;
  const double dt = 1e-5;
  for (int i = 0; i < 100000; ++i) {  // RK2 to t = 1 s
    const Eigen::Vector3d k1 = hitflux::linear_ds_velocity(ds, x);
    x += dt * hitflux::linear_ds_velocity(ds, x + 0.5 * dt * k1);
  }
  const Eigen::Vector3d rates(-2.0, -5.0, -9.0);
  for (int i = 0; i < 3; ++i) {
    CHECK(x(i) - ds.target(i) ==
          doctest::Approx(std::exp(rates(i)) * (x0(i) - ds.target(i))).epsilon(1e-8));
  }
  const hitflux::PostImpactDs post = hitflux::make_post_impact_ds(
      Eigen::Vector3d(0.5, 0.0, 0.3), Eigen::Vector3d::UnitX(), 0.2, 6.0, 0.5);
  CHECK((post.flow.target - Eigen::Vector3d(0.7, 0.0, 0.3)).norm() < 1e-15);
  // 6 / s x 0.2 m = 1.2 m/s uncapped; capped at the contact speed 0.5 m/s.
  CHECK(hitflux::post_impact_ds_velocity(post, Eigen::Vector3d(0.5, 0.0, 0.3)).norm() ==
        doctest::Approx(0.5));
  // Near the stop point the linear flow is below the cap and unchanged.
  const Eigen::Vector3d near(0.69, 0.0, 0.3);
  CHECK((hitflux::post_impact_ds_velocity(post, near) - Eigen::Vector3d(0.06, 0.0, 0.0)).norm() <
        1e-12);
}
