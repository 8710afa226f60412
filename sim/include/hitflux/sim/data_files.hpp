// The simulator's data files: the shipped scenarios and the replay viewer (page template, script,
// three.js and its licence). They live in share/hitflux beside the directory of the running
// executable (<prefix>/bin -> <prefix>/share/hitflux; the build tree stages the same layout
// beside its sim/ directory), so an installed prefix works wherever it is copied. A program kept
// elsewhere names the directory with set_data_directory().
#pragma once

#include <filesystem>

namespace hitflux::sim {

/// <directory of /proc/self/exe>/../share/hitflux, or the directory last given to
/// set_data_directory().
std::filesystem::path data_directory();

/// Makes data_directory() return `directory` from now on (for programs not installed beside
/// share/hitflux).
void set_data_directory(const std::filesystem::path& directory);

/// data_directory() / "scenarios".
std::filesystem::path scenario_directory();

/// data_directory() / relative; throws std::runtime_error naming the full path when the file is
/// missing.
std::filesystem::path data_file(const std::filesystem::path& relative);

}  // namespace hitflux::sim
