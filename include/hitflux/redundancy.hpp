// Task-space velocity control of a redundant arm (paper Section VI): the
// damped pseudo-inverse solution of eq. 13, the null-space projector used by
// the inertia-shaping controllers (eqs. 17, 18, 20, 21), and a second task by
// priority in that null space (a flat striker's orientation).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>

#include "hitflux/linalg.hpp"

namespace hitflux {

/// The damping mu^2 of a damped least-squares inverse: max_damping^2 (1 - (s /
/// threshold)^2) when the manipulability proxy s falls below `threshold`, else 0.
inline double damping_squared(double s, double threshold, double max_damping) noexcept {
  if (!(s < threshold)) return 0.0;
  const double r = s / threshold;
  return max_damping * max_damping * (1.0 - r * r);
}

/// The six entries of a symmetric 3 x 3 matrix, as scalars (a pass of the
/// saturation loop keeps them in registers).
struct Symmetric3 {
  double xx, xy, xz, yy, yz, zz;

  Eigen::Matrix3d matrix() const noexcept {
    Eigen::Matrix3d m;
    m << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return m;
  }
};

/// The damped inverse (G + mu^2 I)^-1 of the Gram matrix G = J J^T (3 x 3) of a
/// translational Jacobian J, with mu^2 = max_damping^2 (1 - (s / threshold)^2)
/// when the manipulability proxy s = sqrt(det(G))^(1/3) falls below `threshold`
/// (m/rad), else mu = 0. Returns false (`inverse` untouched) when G + mu^2 I is
/// not invertible.
inline bool damped_gram_inverse(const Symmetric3& G, double threshold, double max_damping,
                                Symmetric3& inverse) noexcept {
  const double det = G.xx * (G.yy * G.zz - G.yz * G.yz) - G.xy * (G.xy * G.zz - G.yz * G.xz) +
                     G.xz * (G.xy * G.yz - G.yy * G.xz);
  // Far above threshold^6 the damping is 0 whatever the rounding of s, and s
  // is not needed. Below 1e-290, s < 1e-48 leaves mu^2 = max_damping^2 exactly.
  const double threshold2 = threshold * threshold;
  const bool undamped = det > 1.000001 * (threshold2 * threshold2 * threshold2);
  const double s = undamped ? threshold : det > 1e-290 ? linalg::cube_root(std::sqrt(det)) : 0.0;
  const double mu2 = damping_squared(s, threshold, max_damping);
  // The SPD inverse of D = G + mu^2 I from its cofactors (linalg::spd_inverse_3).
  const double dxx = G.xx + mu2, dyy = G.yy + mu2, dzz = G.zz + mu2;
  const double cxx = dyy * dzz - G.yz * G.yz;
  const double cxy = G.xz * G.yz - G.xy * dzz;
  const double cxz = G.xy * G.yz - G.xz * dyy;
  const double damped_det = dxx * cxx + G.xy * cxy + G.xz * cxz;
  const double trace = dxx + dyy + dzz;
  const double ratio = damped_det / (trace * trace * trace / 27.0);
  if (!(ratio > 0.0) || !(dxx > 0.0) || !(cxx > 0.0)) return false;
  const double inv_det = 1.0 / damped_det;
  inverse.xx = cxx * inv_det;
  inverse.xy = cxy * inv_det;
  inverse.xz = cxz * inv_det;
  inverse.yy = (dxx * dzz - G.xz * G.xz) * inv_det;
  inverse.yz = (G.xy * G.xz - dxx * G.yz) * inv_det;
  inverse.zz = (dxx * dyy - G.xy * G.xy) * inv_det;
  return true;
}

/// damped_gram_inverse of a 3 x 3 Gram matrix (its upper triangle read).
inline bool damped_gram_inverse(const Eigen::Matrix3d& JJt, double threshold, double max_damping,
                                Eigen::Matrix3d& inverse) noexcept {
  Symmetric3 result;
  if (!damped_gram_inverse(
          Symmetric3{JJt(0, 0), JJt(0, 1), JJt(0, 2), JJt(1, 1), JJt(1, 2), JJt(2, 2)}, threshold,
          max_damping, result)) {
    return false;
  }
  inverse = result.matrix();
  return true;
}

/// Damped least-squares pseudo-inverse of a translational Jacobian J (3 x N):
/// J^+ = J^T (J J^T + mu^2 I)^-1, damped as damped_gram_inverse (mu = 0: the
/// exact Moore-Penrose inverse of eq. 13). Returns false (pinv then zero) when
/// J J^T + mu^2 I is not invertible.
template <int N>
bool damped_pseudo_inverse(const Eigen::Matrix<double, 3, N>& J, double threshold,
                           double max_damping, Eigen::Matrix<double, N, 3>& pinv) noexcept {
  Eigen::Matrix3d inverse = Eigen::Matrix3d::Zero();
  const bool inverted = damped_gram_inverse(J * J.transpose(), threshold, max_damping, inverse);
  // Written on both paths, so that no caller's compiler sees a pinv it cannot prove written.
  if (inverted) {
    pinv.noalias() = J.transpose() * inverse;
  } else {
    pinv.setZero();
  }
  return inverted;
}

/// Null-space projector N = I - J^+ J (N x N) for a pseudo-inverse J^+ of J:
/// joint rates N z leave the task velocity J q_dot unchanged (exactly when J^+
/// is undamped).
template <int N>
Eigen::Matrix<double, N, N> null_space_projector(const Eigen::Matrix<double, 3, N>& J,
                                                 const Eigen::Matrix<double, N, 3>& pinv) noexcept {
  return Eigen::Matrix<double, N, N>::Identity() - pinv * J;
}

/// Projected gradient with joints locked at their limits: `gradient` (N)
/// projected onto the null space of J_v (3 x N) with the `locked` joints'
/// columns removed, their components zeroed. `pinv` (N x 3) receives the damped
/// pseudo-inverse of the reduced Jacobian. False (outputs partly written) when
/// that pseudo-inverse fails.
template <int N>
bool locked_null_space_gradient(const Eigen::Matrix<double, 3, N>& Jv,
                                const Eigen::Matrix<double, N, 1>& gradient,
                                const std::array<bool, N>& locked, double threshold,
                                double max_damping, Eigen::Matrix<double, N, 3>& pinv,
                                Eigen::Matrix<double, N, 1>& null_gradient) noexcept {
  Eigen::Matrix<double, 3, N> reduced = Jv;
  Eigen::Matrix<double, N, 1> g = gradient;
  for (int i = 0; i < N; ++i) {
    if (locked[static_cast<std::size_t>(i)]) {
      reduced.col(i).setZero();
      g(i) = 0.0;
    }
  }
  if (!damped_pseudo_inverse<N>(reduced, threshold, max_damping, pinv)) return false;
  null_gradient = null_space_projector<N>(reduced, pinv) * g;
  for (int i = 0; i < N; ++i) {
    if (locked[static_cast<std::size_t>(i)]) null_gradient(i) = 0.0;
  }
  return true;
}

/// Saturation in the null space (Flacco, De Luca and Khatib, ICRA 2012), at
/// the velocity level: joint rates qd (N, rad/s) realising the task velocity
/// f (3, m/s) of J (3 x N) with every joint within [lo, hi] (N, rad/s, lo <= 0
/// <= hi). When the eq. 13 solution leaves the bounds, the joint that leaves
/// them by the largest factor is held at its bound and the task is re-solved
/// with the others, at most N - 1 times. `free_joints` (N) receives
/// 1 for joints left free and 0 for held ones; `pinv` the damped pseudo-inverse
/// of J with the held joints' columns zeroed. Returns the number of held
/// joints, or -1 when the pseudo-inverse of J itself fails (outputs then
/// unspecified); when holding a joint leaves joints that cannot be inverted,
/// that joint is released and the previous solution returned. The
/// task is realised exactly when the free joints can (qd may still leave the
/// bounds when they cannot: the caller scales or clips).
///
/// Fixed work: all N passes (damped inverse, solution, bound scan) run on
/// every call, and those after the solution is found change nothing, so the
/// number of damped inverses does not depend on how many joints saturate (a
/// real-time cycle costs its worst case every time).
template <int N>
int saturated_task_velocity(const Eigen::Matrix<double, 3, N>& J, const Eigen::Vector3d& f,
                            const Eigen::Matrix<double, N, 1>& lo,
                            const Eigen::Matrix<double, N, 1>& hi, double threshold,
                            double max_damping, Eigen::Matrix<double, N, 1>& qd,
                            Eigen::Matrix<double, N, 3>& pinv,
                            Eigen::Matrix<double, N, 1>& free_joints) noexcept {
  // The held joints' rates (0 for a free joint) and the free joints (1, else
  // 0) of the current pass and of the pass kept.
  Eigen::Matrix<double, N, 1> held = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, N, 1> kept_held = held;
  free_joints.setOnes();
  // Each pass needs only (J_w J_w^T + mu^2 I)^-1 (J_w: J with the held
  // joints' columns zeroed) and the multiplier it gives; J_w^+ and qd are
  // formed once, for the pass kept.
  Symmetric3 inverse{0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  Symmetric3 kept_inverse = inverse;
  Eigen::Vector3d kept_multiplier = Eigen::Vector3d::Zero();
  int held_count = 0;
  int last_held = -1;
  int result = 0;
  bool done = false;
  // J_w J_w^T and the task velocity left to the free joints, f - J held: the
  // full ones, then each joint held leaves them (a rank-one downdate).
  Symmetric3 gram{0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  for (int j = 0; j < N; ++j) {
    const double a = J(0, j), b = J(1, j), c = J(2, j);
    gram.xx += a * a;
    gram.xy += a * b;
    gram.xz += a * c;
    gram.yy += b * b;
    gram.yz += b * c;
    gram.zz += c * c;
  }
  double r0 = f(0), r1 = f(1), r2 = f(2);
  for (int pass = 0; pass < N; ++pass) {
    const bool inverted = damped_gram_inverse(gram, threshold, max_damping, inverse);
    const Eigen::Vector3d multiplier = inverse.matrix() * Eigen::Vector3d(r0, r1, r2);
    // The free joint that leaves its bounds by the largest factor (infinite
    // for a zero bound).
    int worst = -1;
    double worst_excess = 1.0;
    double worst_rate = 0.0;
    for (int i = 0; i < N; ++i) {
      if (free_joints(i) == 0.0) continue;
      const double rate =
          J(0, i) * multiplier(0) + J(1, i) * multiplier(1) + J(2, i) * multiplier(2);
      const double bound = rate > hi(i) ? hi(i) : (rate < lo(i) ? lo(i) : rate);
      if (bound == rate) continue;
      const double excess = bound == 0.0 ? INFINITY : rate / bound;
      if (worst < 0 || excess > worst_excess) {
        worst = i;
        worst_excess = excess;
        worst_rate = rate;
      }
    }
    if (done) continue;
    if (!inverted) {
      done = true;
      if (last_held < 0) {
        result = -1;
        continue;
      }
      // The joints left cannot be inverted: release the last one held, that
      // is, keep the previous pass (outside the bounds: the caller scales or
      // clips).
      free_joints(last_held) = 1.0;
      result = held_count - 1;
      continue;
    }
    kept_inverse = inverse;
    kept_multiplier = multiplier;
    kept_held = held;
    if (worst < 0 || held_count == N - 1) {
      done = true;
      result = held_count;
      continue;
    }
    held(worst) = worst_rate > hi(worst) ? hi(worst) : lo(worst);
    free_joints(worst) = 0.0;
    last_held = worst;
    ++held_count;
    const double a = J(0, worst), b = J(1, worst), c = J(2, worst);
    gram.xx -= a * a;
    gram.xy -= a * b;
    gram.xz -= a * c;
    gram.yy -= b * b;
    gram.yz -= b * c;
    gram.zz -= c * c;
    r0 -= a * held(worst);
    r1 -= b * held(worst);
    r2 -= c * held(worst);
  }
  // free_joints is the kept pass's: a release restores the mask before it.
  for (int i = 0; i < N; ++i) {
    qd(i) = kept_held(i) +
            free_joints(i) * (J(0, i) * kept_multiplier(0) + J(1, i) * kept_multiplier(1) +
                              J(2, i) * kept_multiplier(2));
  }
  pinv.noalias() = (J * free_joints.asDiagonal()).transpose() * kept_inverse.matrix();
  return result;
}

/// The damped inverse (A A^T + mu^2 I)^-1 of a 2-row Jacobian A (2 x N), mu as
/// in damped_gram_inverse with the proxy sqrt(det(A A^T))^(1/2) against
/// `threshold` (rad/rad). Returns false (`inverse` untouched) when the damped
/// matrix is not invertible.
template <int N>
bool damped_gram_inverse_2(const Eigen::Matrix<double, 2, N>& A, double threshold,
                           double max_damping, Eigen::Matrix2d& inverse) noexcept {
  const Eigen::Matrix2d AAt = A * A.transpose();
  const double det = AAt.determinant();
  const double s = det > 0.0 ? std::sqrt(std::sqrt(det)) : 0.0;
  const double mu2 = damping_squared(s, threshold, max_damping);
  const Eigen::Matrix2d damped = AAt + mu2 * Eigen::Matrix2d::Identity();
  const double damped_det = damped.determinant();
  if (!(damped_det > 0.0) || !std::isfinite(damped_det)) return false;
  inverse << damped(1, 1), -damped(0, 1), -damped(1, 0), damped(0, 0);
  inverse /= damped_det;
  return true;
}

/// A 2-row task J2 qd = v2 (e.g. the face alignment of face_alignment.hpp) by
/// priority in the null space of a first task (Siciliano and Slotine, ICAR
/// 1991): `first_null` (N x N) is the first task's null-space projector N1
/// (symmetric; e.g. I - J1^+ J1 with held joints' rows and columns zeroed) and
/// `primary` (N) its solution. `correction` receives (J2 N1)^+ (v2 - J2 primary),
/// which leaves the first task's velocity unchanged, and `both_null` (N x N)
/// N12 = N1 - (J2 N1)^+ (J2 N1), the projector that keeps both tasks (for the
/// inertia terms and q_m, eqs. 15-21). (J2 N1)^+ is damped as
/// damped_pseudo_inverse does, with its manipulability proxy
/// sqrt(det(J2 N1 N1^T J2^T))^(1/2) against `threshold` (rad/rad). Returns
/// false (outputs unspecified) when the pseudo-inverse fails.
template <int N>
bool second_task_in_null_space(const Eigen::Matrix<double, 2, N>& J2, const Eigen::Vector2d& v2,
                               const Eigen::Matrix<double, N, N>& first_null,
                               const Eigen::Matrix<double, N, 1>& primary, double threshold,
                               double max_damping, Eigen::Matrix<double, N, 1>& correction,
                               Eigen::Matrix<double, N, N>& both_null) noexcept {
  const Eigen::Matrix<double, 2, N> J2_projected = J2 * first_null;
  Eigen::Matrix2d inverse;
  if (!damped_gram_inverse_2<N>(J2_projected, threshold, max_damping, inverse)) return false;
  const Eigen::Matrix<double, N, 2> pinv2 = J2_projected.transpose() * inverse;
  correction.noalias() = pinv2 * (v2 - J2 * primary);
  both_null.noalias() = first_null - pinv2 * J2_projected;
  return true;
}

/// The 2-row task J2 qd = v2 by priority after the 3-row task of J (3 x N)
/// whose saturated solution `primary` (N) holds the joints with
/// `free_joints`(i) = 0 (saturated_task_velocity), scaled into the bounds with
/// saturation in the null space (after Flacco, De Luca and Khatib's SNS, ICRA
/// 2012): each pass solves the second task in the first task's null space
/// (as second_task_in_null_space) and scales it by the largest s <= 1 that keeps
/// primary + s correction within [lo, hi] (N, rad/s); the joint that bounds s
/// is then held at its primary rate and the task re-solved with the others
/// (while at least four joints are free: three for the first task, one for its
/// null space; a pass whose solution would change J primary by more than 1e-9
/// relative is not used). The pass that leaves the smallest second-task error
/// |v2 - J2 (primary + s correction)| is kept, no correction at all included:
/// `correction` receives s times its solution (zero when none helps; J primary
/// unchanged by it, within the bounds) and `both_null` (N x N) the projector
/// that keeps both tasks and every held joint (for the inertia terms and q_m;
/// the first task's own when no correction is kept). Returns that scale s in
/// [0, 1] (0 also when fewer than four joints are free to begin with), or -1
/// when the first task's pseudo-inverse fails (outputs then unspecified).
///
/// Fixed work: all N passes run on every call. A pass works on 3 x 3 and
/// 2 x N pieces only: J_w J_w^T and J2 W J^T (W the free joints, J_w = J W)
/// are downdated by one rank-one term per joint held, and J2 N1 = J2 W -
/// (J2 J_w^+) J_w; the N x N projector is formed once, for the pass kept.
template <int N>
double saturated_second_task(const Eigen::Matrix<double, 3, N>& J,
                             const Eigen::Matrix<double, N, 1>& free_joints,
                             const Eigen::Matrix<double, 2, N>& J2, const Eigen::Vector2d& v2,
                             const Eigen::Matrix<double, N, 1>& primary,
                             const Eigen::Matrix<double, N, 1>& lo,
                             const Eigen::Matrix<double, N, 1>& hi, double threshold,
                             double max_damping, Eigen::Matrix<double, N, 1>& correction,
                             Eigen::Matrix<double, N, N>& both_null) noexcept {
  using Vec = Eigen::Matrix<double, N, 1>;
  // The largest s <= 1 with primary + s candidate within the bounds; `binding` the joint at it.
  const auto fit_into_bounds = [&](const Vec& candidate, int& binding) {
    double scale = 1.0;
    binding = -1;
    for (int i = 0; i < N; ++i) {
      if (candidate(i) == 0.0) continue;
      const double room = candidate(i) > 0.0 ? hi(i) - primary(i) : lo(i) - primary(i);
      const double fit = linalg::max_of(room / candidate(i), 0.0);
      if (fit < scale) {
        scale = fit;
        binding = i;
      }
    }
    return scale;
  };
  // A pass's solution is used only if it keeps the first task.
  const auto keeps_first_task = [&](const Vec& candidate) {
    return (J * candidate).norm() <= 1e-9 * (1.0 + candidate.norm());
  };
  const Eigen::Vector2d residual = v2 - J2 * primary;  // the second task left by the first
  const double no_correction_error = residual.squaredNorm();
  Vec free = free_joints;
  Eigen::Matrix3d gram = Eigen::Matrix3d::Zero();  // J_w J_w^T
  Eigen::Matrix<double, 2, 3> coupling;            // J2 W J^T
  coupling.setZero();
  for (int j = 0; j < N; ++j) {
    gram.noalias() += free(j) * J.col(j) * J.col(j).transpose();
    coupling.noalias() += free(j) * J2.col(j) * J.col(j).transpose();
  }
  // The pass kept: its free joints, J2 N1, the damped inverse of J2 N1 N1^T J2^T, its correction.
  Vec kept_free = free;
  Eigen::Matrix<double, 2, N> kept_projected;
  kept_projected.setZero();
  Eigen::Matrix2d kept_inverse = Eigen::Matrix2d::Zero();
  Vec kept_correction = Vec::Zero();
  double kept_scale = 0.0;
  bool kept = false;
  double best_error = no_correction_error;
  Eigen::Matrix3d inverse = Eigen::Matrix3d::Zero();
  for (int pass = 0; pass < N; ++pass) {
    const bool inverted = damped_gram_inverse(gram, threshold, max_damping, inverse);
    if (pass == 0 && !inverted) return -1.0;
    bool solved = false;
    Vec candidate = Vec::Zero();
    Eigen::Matrix<double, 2, N> projected;
    projected.setZero();
    Eigen::Matrix2d inverse2 = Eigen::Matrix2d::Zero();
    if (inverted && free.sum() >= 4.0) {
      // J2 N1 = J2 W - (J2 J_w^+) J_w, with J2 J_w^+ = J2 W J^T (J_w J_w^T + mu^2 I)^-1.
      const Eigen::Matrix<double, 2, 3> through = coupling * inverse;
      for (int j = 0; j < N; ++j) projected.col(j) = free(j) * (J2.col(j) - through * J.col(j));
      if (damped_gram_inverse_2<N>(projected, threshold, max_damping, inverse2)) {
        candidate.noalias() = projected.transpose() * (inverse2 * residual);
        solved = keeps_first_task(candidate);
      }
    }
    int binding = -1;
    const double scale = solved ? fit_into_bounds(candidate, binding) : 1.0;
    if (solved) {
      const double error = (residual - scale * (J2 * candidate)).squaredNorm();
      if (error < best_error) {
        best_error = error;
        kept = true;
        kept_free = free;
        kept_projected = projected;
        kept_inverse = inverse2;
        kept_correction = scale * candidate;
        kept_scale = scale;
      }
    }
    if (binding >= 0) {
      free(binding) = 0.0;
      gram.noalias() -= J.col(binding) * J.col(binding).transpose();
      coupling.noalias() -= J2.col(binding) * J.col(binding).transpose();
    }
  }
  // The projectors of the pass kept (or, without one, of the caller's free
  // joints), N x N, formed once: N1 (as null_space_projector) and N12 = N1 -
  // (J2 N1)^+ (J2 N1).
  const Vec& mask = kept ? kept_free : free_joints;
  const Eigen::Matrix<double, 3, N> Jw = J * mask.asDiagonal();
  Eigen::Matrix<double, N, 3> pinv;
  if (!damped_pseudo_inverse<N>(Jw, threshold, max_damping, pinv)) return -1.0;
  both_null.noalias() = null_space_projector<N>(Jw, pinv) * mask.asDiagonal();
  // The same work whether a pass is kept or not.
  const Eigen::Matrix<double, N, 2> pinv2 = kept_projected.transpose() * kept_inverse;
  both_null.noalias() -= pinv2 * kept_projected;
  correction = kept_correction;
  return kept_scale;
}

/// Two tasks by priority at the velocity level: the primary J1 qd = v1 (3 rows,
/// e.g. the tool's velocity of eq. 13) by the damped pseudo-inverse, the
/// secondary J2 qd = v2 (2 rows) in the null space N1 = I - J1^+ J1 of the
/// first (second_task_in_null_space): qd = J1^+ v1 + (J2 N1)^+ (v2 - J2 J1^+ v1),
/// `both_null` N12. Returns false (outputs unspecified) when a pseudo-inverse
/// fails.
template <int N>
bool prioritized_two_task_velocity(const Eigen::Matrix<double, 3, N>& J1, const Eigen::Vector3d& v1,
                                   const Eigen::Matrix<double, 2, N>& J2, const Eigen::Vector2d& v2,
                                   double threshold, double max_damping,
                                   Eigen::Matrix<double, N, 1>& qd,
                                   Eigen::Matrix<double, N, N>& both_null) noexcept {
  Eigen::Matrix<double, N, 3> pinv1;
  if (!damped_pseudo_inverse<N>(J1, threshold, max_damping, pinv1)) return false;
  const Eigen::Matrix<double, N, N> N1 = null_space_projector<N>(J1, pinv1);
  const Eigen::Matrix<double, N, 1> primary = pinv1 * v1;
  Eigen::Matrix<double, N, 1> correction;
  if (!second_task_in_null_space<N>(J2, v2, N1, primary, threshold, max_damping, correction,
                                    both_null)) {
    return false;
  }
  qd.noalias() = primary + correction;
  return true;
}

}  // namespace hitflux
