// SHA-256 (FIPS 180-4), used to stamp generated code with the hash of the URDF
// it was generated from.
#pragma once

#include <string>

namespace hitflux::codegen {

/// Lower-case hexadecimal SHA-256 digest (64 characters) of `bytes`.
std::string sha256_hex(const std::string& bytes);

}  // namespace hitflux::codegen
