#include "hitflux/version.hpp"

namespace hitflux {

std::string_view version() noexcept { return kVersion; }

}  // namespace hitflux
