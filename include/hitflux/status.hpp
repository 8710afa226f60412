// Status codes of the real-time path (no exceptions there): three tiers as in
// orocos KDL's SolverI, each code with a static message.
#pragma once

#include <cstdint>
#include <string_view>

namespace hitflux {

enum class StatusTier : std::uint8_t {
  kOk,        ///< result valid
  kDegraded,  ///< result valid but less accurate or clipped; keep going with care
  kFailed,    ///< no result; outputs were left unchanged
};

// clang-format off
enum class [[nodiscard]] Status : std::uint8_t {
  kOk = 0,
  kNonFiniteInput,         ///< NaN or Inf in q, a direction or another input
  kMassMatrixNotPositive,  ///< M(q) lost positive definiteness (corrupt model)
  kSingularConfiguration,  ///< J M^-1 J^T is singular: the task-space inertia is unbounded
  kInvalidArgument,        ///< e.g. a zero direction or a non-positive step
  kInfeasibleBounds,       ///< a lower bound above its upper bound: no feasible point
  kNotPositiveDefinite,    ///< a QP Hessian that is not positive definite on the free set
  kIterationLimit,         ///< an iteration cap was reached
  kCommandLimited,         ///< a command was scaled or clipped into the joint limits
  kTargetOutOfReach,       ///< a placement needs more flux than the hit point allows
  kNumericalOverflow,      ///< finite inputs whose magnitudes overflow double arithmetic
  kQpBudgetExhausted,      ///< a QP's iteration budget ran out: its best feasible iterate is used
  kInvalidTimeStep,        ///< a control period dt that is not finite and > 0
  kNotConfigured,          ///< a lifecycle transition that needs a configuration, before configure
  kNotActive,              ///< a per-cycle call or deactivate while the controller is not active
  kActive,                 ///< configure, activate or cleanup while the controller is active
  kCount
};
// clang-format on

namespace detail {
struct StatusInfo {
  StatusTier tier;
  std::string_view message;
};
inline constexpr StatusInfo kStatusTable[] = {
    {StatusTier::kOk, "ok"},
    {StatusTier::kFailed, "non-finite (NaN or Inf) input"},
    {StatusTier::kFailed, "joint-space mass matrix is not positive definite"},
    {StatusTier::kFailed,
     "singular configuration: task-space mobility J M^-1 J^T is not invertible"},
    {StatusTier::kFailed, "invalid argument"},
    {StatusTier::kFailed, "infeasible bounds: a lower bound exceeds its upper bound"},
    {StatusTier::kFailed, "QP Hessian is not positive definite"},
    {StatusTier::kFailed, "iteration limit reached"},
    {StatusTier::kDegraded,
     "command scaled or clipped into the joint velocity and position limits: the task "
     "velocity is not fully achieved"},
    {StatusTier::kFailed,
     "target out of reach: it needs more hitting flux than is achievable from this hit point"},
    {StatusTier::kFailed,
     "numerical overflow: the inputs are finite but their magnitudes overflow double arithmetic"},
    {StatusTier::kDegraded,
     "QP iteration budget exhausted: the best feasible iterate is used, not the minimiser"},
    {StatusTier::kFailed, "invalid time step: the control period dt must be finite and > 0 s"},
    {StatusTier::kFailed, "not configured: configure must succeed first"},
    {StatusTier::kFailed, "not active: activate first"},
    {StatusTier::kFailed, "active: deactivate first"},
};
static_assert(sizeof(kStatusTable) / sizeof(kStatusTable[0]) ==
              static_cast<std::size_t>(Status::kCount));
}  // namespace detail

constexpr StatusTier tier(Status s) noexcept {
  return detail::kStatusTable[static_cast<std::size_t>(s)].tier;
}
constexpr std::string_view message(Status s) noexcept {
  return detail::kStatusTable[static_cast<std::size_t>(s)].message;
}
/// The result is usable: kOk or a degraded code (check nominal() for full accuracy).
constexpr bool succeeded(Status s) noexcept { return tier(s) != StatusTier::kFailed; }
/// The result is exact as specified: kOk only.
constexpr bool nominal(Status s) noexcept { return tier(s) == StatusTier::kOk; }
/// No result: outputs were left unchanged (or set to their documented safe value).
constexpr bool failed(Status s) noexcept { return tier(s) == StatusTier::kFailed; }

}  // namespace hitflux
