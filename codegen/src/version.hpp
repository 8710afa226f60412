#pragma once

namespace hitflux::codegen {
/// Written into every generated file's banner; bump it whenever the emitted
/// code changes for the same URDF.
inline constexpr const char* kGeneratorVersion = "0.2.0";
}  // namespace hitflux::codegen
