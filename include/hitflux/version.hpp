#pragma once

#include <string_view>

namespace hitflux {

inline constexpr std::string_view kVersion = "0.1.0";

/// Version of the compiled library (compare with kVersion to detect a header /
/// library mismatch).
std::string_view version() noexcept;

}  // namespace hitflux
