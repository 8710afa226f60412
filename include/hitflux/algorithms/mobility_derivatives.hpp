// Closed-form partial derivatives of the translational mobility
// A(q) = J_v(q) M(q)^-1 J_v(q)^T contracted with joint-rate vectors, in O(N)
// per vector instead of forming dJ/dq_k and dM/dq_k (N^2 and N^3 entries).
//
// Perturbing q_k moves every link j >= k rigidly: a rotation about joint k's
// axis (revolute) or a translation along it (prismatic). With that, for a
// joint-rate vector y and base-frame axes z_i (the columns of the tool
// Jacobian J give z_i and J_v,i):
//
//   dJ_v/dq_k y = omega_k(y) x J_v,k + [k revolute] z_k x sum_{i>k} y_i J_v,i     (1)
//
// and, with omega_{k-1}, u_k = velocity of the point p_k carried by link k-1,
// P_k and H_k the total linear momentum and the angular momentum about p_k of
// links k..N-1 (all at rates y), the kinetic energy T = 1/2 y^T M y obeys
//
//   dT/dq_k = u_k . (z_k x P_k) + omega_{k-1} . (z_k x H_k)   (revolute)       (2)
//   dT/dq_k = omega_{k-1} . (z_k x P_k)                         (prismatic).
//
// Every term of (2) is a dot product, so it is evaluated in link k's own frame,
// where z_k is the constant joint axis and the link inertias are constants: a
// forward velocity recursion and a backward momentum recursion in local frames
// (as in recursive Newton-Euler, Featherstone 2008, sec. 5.3). Polarising (2)
// (a bilinear form in two rate vectors) gives y_a^T dM/dq_k y_b. Both are
// checked in the tests against the generated dM/dq_k and dJ/dq_k to round-off.
#pragma once

#include <utility>

#include "hitflux/algorithms/crba.hpp"
#include "hitflux/algorithms/kinematics.hpp"

namespace hitflux::algorithms {

/// Joint k's factors of the derivative terms for C joint-rate columns y_b, in
/// link k's frame: y_a^T dM/dq_k y_b = half(a, b) + half(b, a) (eq. 2
/// polarised) and jacobian.col(b) = dJ_v/dq_k y_b (eq. 1, base frame).
template <typename S, int C>
struct JointDerivativeFactors {
  bool revolute = true;
  std::array<Vec3<S>, C> velocity;      ///< u_k, velocity of link k's origin
  std::array<Vec3<S>, C> omega_parent;  ///< omega_{k-1}
  std::array<Vec3<S>, C> z_cross_p;     ///< z_k x P_k
  std::array<Vec3<S>, C> z_cross_h;     ///< z_k x H_k
  Eigen::Matrix<S, 3, C> jacobian;

  /// The terms of eq. 2 that pair rates a (velocities) with momenta at rates b.
  S half(int a, int b) const {
    const auto ua = static_cast<std::size_t>(a);
    const auto ub = static_cast<std::size_t>(b);
    const S linear = velocity[ua].dot(z_cross_p[ub]);
    if (!revolute) return S(omega_parent[ua].dot(z_cross_p[ub]));
    const S angular = omega_parent[ua].dot(z_cross_h[ub]);
    return linear + angular;
  }
};

/// For the C columns y_b of Y (N x C), calls visit(k, factors) for k = N-1
/// down to 0 with joint k's JointDerivativeFactors, from the joint transforms
/// X and the tool Jacobian J (6 x N, rows [linear; angular], base frame). One
/// forward pass over the chain, then one backward pass that finishes joint k's
/// factors as soon as the momenta of links k..N-1 are known, so that a
/// straight-line translation keeps few values live.
template <typename S, int N, int C, class Visit>
void visit_mobility_derivative_factors(const ChainModel<N>& chain, const JointTransforms<S, N>& X,
                                       const Eigen::Matrix<S, 6, N>& J,
                                       const Eigen::Matrix<S, N, C>& Y, Visit&& visit) {
  // Forward pass, per link i and column b: in link i's frame, omega_{i-1} and
  // the velocity of link i's origin; in the base frame omega_i.
  std::array<std::array<Vec3<S>, C>, N> omega_parent, velocity, omega_base;
  for (int b = 0; b < C; ++b) {
    const auto ub = static_cast<std::size_t>(b);
    Vec3<S> w = Vec3<S>::Zero();
    Vec3<S> v = Vec3<S>::Zero();
    Vec3<S> w_base = Vec3<S>::Zero();
    for (int i = 0; i < N; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const Mat3<S> Rt = X.rotation[ui].transpose();
      const Vec3<S> axis = constant_vector<S>(chain.joints[ui].axis);
      v = Rt * Vec3<S>(v + w.cross(X.translation[ui]));
      w = Rt * w;
      omega_parent[ui][ub] = w;
      if (chain.joints[ui].type == JointType::kRevolute) {
        w = w + axis * Y(i, b);
        w_base = w_base + Vec3<S>(J.template block<3, 1>(3, i)) * Y(i, b);
      } else {
        v = v + axis * Y(i, b);
      }
      velocity[ui][ub] = v;
      omega_base[ui][ub] = w_base;
    }
  }
  // Backward pass: momenta p, h of links k..N-1 (frame k, about its origin) and
  // suffix = sum_{i>k} y_i J_v,i, per column.
  std::array<Vec3<S>, C> p, h, suffix;
  JointDerivativeFactors<S, C> f;
  for (int k = N - 1; k >= 0; --k) {
    const auto uk = static_cast<std::size_t>(k);
    const JointData& joint = chain.joints[uk];
    const bool revolute = joint.type == JointType::kRevolute;
    const BodyInertia<S> I = link_inertia<S>(chain, k);
    const Vec3<S> axis = constant_vector<S>(joint.axis);
    const Vec3<S> jv = J.template block<3, 1>(0, k);
    const Vec3<S> z = revolute ? Vec3<S>(J.template block<3, 1>(3, k)) : jv;
    f.revolute = revolute;
    for (int b = 0; b < C; ++b) {
      const auto ub = static_cast<std::size_t>(b);
      const Vec3<S>& v = velocity[uk][ub];
      const Vec3<S> w =
          revolute ? Vec3<S>(omega_parent[uk][ub] + axis * Y(k, b)) : omega_parent[uk][ub];
      Vec3<S> link_p = v * I.mass + w.cross(I.moment);
      Vec3<S> link_h = I.inertia * w + I.moment.cross(v);
      if (k + 1 < N) {
        const Mat3<S>& R = X.rotation[uk + 1];
        const Vec3<S> child_p = R * p[ub];
        link_p = link_p + child_p;
        link_h = link_h + R * h[ub] + X.translation[uk + 1].cross(child_p);
        Vec3<S> djv = omega_base[uk][ub].cross(jv);
        if (revolute) djv = djv + z.cross(suffix[ub]);
        f.jacobian.col(b) = djv;
        suffix[ub] = suffix[ub] + jv * Y(k, b);
      } else {
        f.jacobian.col(b) = omega_base[uk][ub].cross(jv);
        suffix[ub] = jv * Y(k, b);
      }
      p[ub] = link_p;
      h[ub] = link_h;
      f.velocity[ub] = v;
      f.omega_parent[ub] = omega_parent[uk][ub];
      f.z_cross_p[ub] = axis.cross(link_p);
      f.z_cross_h[ub] = axis.cross(link_h);
    }
    visit(k, std::as_const(f));
  }
}

/// For the C columns y_b of Y (N x C), calls visit(k, jacobian_term, mass_term)
/// for k = N-1 down to 0 with
///   jacobian_term (3 x C) = dJ_v/dq_k Y       (eq. 1),
///   mass_term     (C x C) = Y^T dM/dq_k Y     (eq. 2 polarised, symmetric).
template <typename S, int N, int C, class Visit>
void visit_mobility_derivative_terms(const ChainModel<N>& chain, const JointTransforms<S, N>& X,
                                     const Eigen::Matrix<S, 6, N>& J,
                                     const Eigen::Matrix<S, N, C>& Y, Visit&& visit) {
  Eigen::Matrix<S, C, C> mass_term;
  visit_mobility_derivative_factors<S, N, C>(
      chain, X, J, Y, [&](int k, const JointDerivativeFactors<S, C>& f) {
        for (int a = 0; a < C; ++a) {
          for (int b = a; b < C; ++b) {
            mass_term(a, b) = f.half(a, b) + f.half(b, a);
            mass_term(b, a) = mass_term(a, b);
          }
        }
        visit(k, f.jacobian, std::as_const(mass_term));
      });
}

/// For the C columns y_b of Y (N x C) and every joint k:
///   jacobian_term[k] (3 x C) = dJ_v/dq_k Y,
///   mass_term[k]     (C x C) = Y^T dM/dq_k Y,
/// from the joint transforms X and the tool Jacobian J.
template <typename S, int N, int C>
void mobility_derivative_terms(const ChainModel<N>& chain, const JointTransforms<S, N>& X,
                               const Eigen::Matrix<S, 6, N>& J, const Eigen::Matrix<S, N, C>& Y,
                               std::array<Eigen::Matrix<S, 3, C>, N>& jacobian_term,
                               std::array<Eigen::Matrix<S, C, C>, N>& mass_term) {
  visit_mobility_derivative_terms<S, N, C>(
      chain, X, J, Y,
      [&](int k, const Eigen::Matrix<S, 3, C>& jt, const Eigen::Matrix<S, C, C>& mt) {
        jacobian_term[static_cast<std::size_t>(k)] = jt;
        mass_term[static_cast<std::size_t>(k)] = mt;
      });
}

/// dLambda_t/dq_k (N matrices 3 x 3, symmetric) = -Lambda dA_k Lambda
///   = W^T dM_k W - E_k - E_k^T, E_k = Lambda dJ_v,k W,
/// for W = M^-1 J_v^T Lambda (N x 3) and Lambda = Lambda_t (symmetric). Entry
/// (a, b) only needs E_k(a, b) and E_k(b, a), so the six distinct entries are
/// formed along the diagonals b = a + s (mod 3), s = 0, 1: each diagonal is the
/// same computation for a = 0, 1, 2 with the columns of W shifted by s, which
/// the generator prints as one computation on three lanes.
template <typename S, int N>
void translational_inertia_gradient(const ChainModel<N>& chain, const JointTransforms<S, N>& X,
                                    const Eigen::Matrix<S, 6, N>& J,
                                    const Eigen::Matrix<S, N, 3>& W, const Mat3<S>& Lambda,
                                    std::array<Mat3<S>, N>& gradient) {
  visit_mobility_derivative_factors<S, N, 3>(
      chain, X, J, W, [&](int k, const JointDerivativeFactors<S, 3>& f) {
        // E(a, b) = lambda_a . dJ_v,k w_b (row a of Lambda).
        auto E = [&](int a, int b) -> S { return S(Lambda.row(a).dot(f.jacobian.col(b))); };
        Mat3<S>& out = gradient[static_cast<std::size_t>(k)];
        // Each quantity for a = 0, 1, 2 in turn (named, so that the symbolic
        // scalar sees them in this order).
        for (int s = 0; s < 2; ++s) {
          std::array<S, 3> e_ab, e_ba, h_ab, h_ba;
          for (int a = 0; a < 3; ++a) h_ab[static_cast<std::size_t>(a)] = f.half(a, (a + s) % 3);
          for (int a = 0; a < 3; ++a) h_ba[static_cast<std::size_t>(a)] = f.half((a + s) % 3, a);
          for (int a = 0; a < 3; ++a) e_ab[static_cast<std::size_t>(a)] = E(a, (a + s) % 3);
          for (int a = 0; a < 3; ++a) e_ba[static_cast<std::size_t>(a)] = E((a + s) % 3, a);
          for (int a = 0; a < 3; ++a) {
            const auto ua = static_cast<std::size_t>(a);
            const int b = (a + s) % 3;
            const S mass = h_ab[ua] + h_ba[ua];
            const S minus_e = mass - e_ab[ua];
            out(a, b) = minus_e - e_ba[ua];
            out(b, a) = out(a, b);
          }
        }
      });
}

/// gradient(k) = 2 u^T dJ_v,k w - w^T dM_k w for a Cartesian vector u (3) and
/// joint rates w (N): the gradient over q of 2 u^T J_v w - w^T M w at fixed u
/// and w (with w = M^-1 J_v^T u, that of u^T A u), from one column of the
/// factors above.
template <typename S, int N>
void mobility_gradient(const ChainModel<N>& chain, const JointTransforms<S, N>& X,
                       const Eigen::Matrix<S, 6, N>& J, const Vec3<S>& u,
                       const Eigen::Matrix<S, N, 1>& w, Eigen::Matrix<S, N, 1>& gradient) {
  visit_mobility_derivative_factors<S, N, 1>(chain, X, J, w,
                                             [&](int k, const JointDerivativeFactors<S, 1>& f) {
                                               const S jacobian_term = u.dot(f.jacobian.col(0));
                                               const S half = f.half(0, 0);
                                               gradient(k) = S(2) * jacobian_term - (half + half);
                                             });
}

/// gradient(k) = tr(P dA_k) = 2 tr(P dJ_v,k X) - tr(P X^T dM_k X) for a
/// symmetric P (3 x 3) and X = M^-1 J_v^T (N x 3): the contraction of dA/dq_k
/// with one symmetric matrix that a scalar function of Lambda_t needs (for the
/// Stein divergence, P = Lambda G Lambda), without forming dA_k or dLambda_k.
template <typename S, int N>
void mobility_trace_gradient(const ChainModel<N>& chain, const JointTransforms<S, N>& X,
                             const Eigen::Matrix<S, 6, N>& J, const Eigen::Matrix<S, N, 3>& Y,
                             const Mat3<S>& P, Eigen::Matrix<S, N, 1>& gradient) {
  visit_mobility_derivative_terms<S, N, 3>(
      chain, X, J, Y, [&](int k, const Mat3<S>& jacobian_term, const Mat3<S>& mass_term) {
        S jacobian_trace = S(0);
        S mass_trace = S(0);
        for (int c = 0; c < 3; ++c) {
          for (int r = 0; r < 3; ++r) jacobian_trace = jacobian_trace + P(c, r) * jacobian_term(r, c);
          mass_trace = mass_trace + P(c, c) * mass_term(c, c);
          for (int r = 0; r < c; ++r) mass_trace = mass_trace + S(2) * P(r, c) * mass_term(r, c);
        }
        gradient(k) = S(2) * jacobian_trace - mass_trace;
      });
}

}  // namespace hitflux::algorithms
