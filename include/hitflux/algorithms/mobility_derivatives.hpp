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

#include "hitflux/algorithms/crba.hpp"
#include "hitflux/algorithms/kinematics.hpp"

namespace hitflux::algorithms {

/// For the C columns y_b of Y (N x C), calls visit(k, jacobian_term, mass_term)
/// for k = N-1 down to 0 with
///   jacobian_term (3 x C) = dJ_v/dq_k Y       (eq. 1),
///   mass_term     (C x C) = Y^T dM/dq_k Y     (eq. 2 polarised, symmetric),
/// from the joint transforms X and the tool Jacobian J (6 x N, rows [linear;
/// angular], base frame). One forward pass over the chain, then one backward
/// pass that finishes joint k's terms as soon as the momenta of links k..N-1
/// are known, so that a straight-line translation keeps few values live.
template <typename S, int N, int C, class Visit>
void visit_mobility_derivative_terms(const ChainModel<N>& chain, const JointTransforms<S, N>& X,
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
  Eigen::Matrix<S, 3, C> jacobian_term;
  Eigen::Matrix<S, C, C> mass_term;
  for (int k = N - 1; k >= 0; --k) {
    const auto uk = static_cast<std::size_t>(k);
    const JointData& joint = chain.joints[uk];
    const bool revolute = joint.type == JointType::kRevolute;
    const BodyInertia<S> I = link_inertia<S>(chain, k);
    const Vec3<S> axis = constant_vector<S>(joint.axis);
    const Vec3<S> jv = J.template block<3, 1>(0, k);
    const Vec3<S> z = revolute ? Vec3<S>(J.template block<3, 1>(3, k)) : jv;
    std::array<Vec3<S>, C> z_cross_p, z_cross_h;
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
        jacobian_term.col(b) = djv;
        suffix[ub] = suffix[ub] + jv * Y(k, b);
      } else {
        jacobian_term.col(b) = omega_base[uk][ub].cross(jv);
        suffix[ub] = jv * Y(k, b);
      }
      p[ub] = link_p;
      h[ub] = link_h;
      z_cross_p[ub] = axis.cross(link_p);
      z_cross_h[ub] = axis.cross(link_h);
    }
    // half_bilinear(a, b) + half_bilinear(b, a) = y_a^T dM/dq_k y_b; for a
    // revolute joint u_k is the velocity of link k's origin.
    auto half_bilinear = [&](std::size_t a, std::size_t b) -> S {
      if (revolute) {
        return S(velocity[uk][a].dot(z_cross_p[b]) + omega_parent[uk][a].dot(z_cross_h[b]));
      }
      return S(omega_parent[uk][a].dot(z_cross_p[b]));
    };
    for (int a = 0; a < C; ++a) {
      for (int b = a; b < C; ++b) {
        const auto ua = static_cast<std::size_t>(a);
        const auto ub = static_cast<std::size_t>(b);
        mass_term(a, b) = half_bilinear(ua, ub) + half_bilinear(ub, ua);
        mass_term(b, a) = mass_term(a, b);
      }
    }
    visit(k, jacobian_term, mass_term);
  }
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
/// for W = M^-1 J_v^T Lambda (N x 3) and Lambda = Lambda_t (symmetric).
template <typename S, int N>
void translational_inertia_gradient(const ChainModel<N>& chain, const JointTransforms<S, N>& X,
                                    const Eigen::Matrix<S, 6, N>& J,
                                    const Eigen::Matrix<S, N, 3>& W, const Mat3<S>& Lambda,
                                    std::array<Mat3<S>, N>& gradient) {
  visit_mobility_derivative_terms<S, N, 3>(
      chain, X, J, W, [&](int k, const Mat3<S>& jacobian_term, const Mat3<S>& mass_term) {
        const Mat3<S> E = Lambda * jacobian_term;
        Mat3<S>& out = gradient[static_cast<std::size_t>(k)];
        for (int c = 0; c < 3; ++c) {
          for (int r = 0; r <= c; ++r) {
            out(r, c) = mass_term(r, c) - E(r, c) - E(c, r);
            out(c, r) = out(r, c);
          }
        }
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
