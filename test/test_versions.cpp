// The generated models are multiversioned (hitflux/generated_code.hpp): on an
// AVX2 machine the loader picks the AVX2 code, with translational_inertia_
// gradient on LaneVectors. Whatever it picks must give bitwise the results of
// the baseline-ISA code (test/support/baseline_models.cpp).
#include <doctest/doctest.h>

#include <cstring>
#include <string>

#include "support/baseline_models.hpp"
#include "support/robots.hpp"

using namespace hitflux::test;

namespace {

template <class A, class B>
bool same_bits(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (int j = 0; j < a.cols(); ++j) {
    for (int i = 0; i < a.rows(); ++i) {
      const double x = a(i, j);
      const double y = b(i, j);
      if (std::memcmp(&x, &y, sizeof x) != 0) return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE_TEMPLATE("the loaded version of each generated function is bitwise the baseline one",
                   Robot, HITFLUX_ALL_ROBOTS) {
#if defined(__x86_64__) && defined(__GNUC__)
  const std::string avx2 = __builtin_cpu_supports("avx2") ? "yes" : "no";
  MESSAGE(Robot::kName << ": CPU has AVX2: " << avx2);
#endif
  constexpr int N = Robot::kDof;
  const hitflux::Model<Robot> model;
  hitflux::Data<Robot> data(model);
  const auto qs = configurations<Robot>(23, 200);
  int mismatches = 0;
  for (const auto& q : qs) {
    Eigen::Matrix<double, N, 2> trig;
    Robot::jacobian_mass_matrix_and_trig(q, data.jacobian, data.mass, trig);
    Eigen::MatrixXd J, M;
    baseline::jacobian_and_mass_matrix(Robot::kName, q, J, M);
    mismatches += !same_bits(J, data.jacobian) || !same_bits(M, data.mass);

    REQUIRE(hitflux::succeeded(hitflux::compute_translational_task_inertia(model, data, q)));
    const Eigen::Matrix<double, N, 3> W =
        data.translational_mobility_solve * data.translational_inertia;
    std::array<Eigen::Matrix3d, N> loaded;
    Robot::translational_inertia_gradient(q, trig, data.jacobian, W, data.translational_inertia,
                                          loaded);
    std::vector<Eigen::Matrix3d> reference;
    baseline::translational_inertia_gradient(Robot::kName, q, trig, data.jacobian, W,
                                             data.translational_inertia, reference);
    for (std::size_t k = 0; k < static_cast<std::size_t>(N); ++k)
      mismatches += !same_bits(loaded[k], reference[k]);
  }
  CHECK(mismatches == 0);
}
