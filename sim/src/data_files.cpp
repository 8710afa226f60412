#include "hitflux/sim/data_files.hpp"

#include <mutex>
#include <stdexcept>
#include <system_error>

namespace hitflux::sim {

namespace {

struct DataDirectory {
  std::mutex mutex;
  std::filesystem::path path;
};

DataDirectory& chosen() {
  static DataDirectory d;
  return d;
}

std::filesystem::path beside_executable() {
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) {
    throw std::runtime_error("cannot locate the running executable (/proc/self/exe: " +
                             error.message() + ") to find share/hitflux");
  }
  return (exe.parent_path() / ".." / "share" / "hitflux").lexically_normal();
}

}  // namespace

std::filesystem::path data_directory() {
  DataDirectory& d = chosen();
  {
    const std::lock_guard lock(d.mutex);
    if (!d.path.empty()) return d.path;
  }
  return beside_executable();
}

void set_data_directory(const std::filesystem::path& directory) {
  DataDirectory& d = chosen();
  const std::lock_guard lock(d.mutex);
  d.path = directory;
}

std::filesystem::path scenario_directory() { return data_directory() / "scenarios"; }

std::filesystem::path data_file(const std::filesystem::path& relative) {
  std::filesystem::path path = data_directory() / relative;
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw std::runtime_error(path.string() +
                             " is missing (a data file of hitflux-sim, installed "
                             "under share/hitflux)");
  }
  return path;
}

}  // namespace hitflux::sim
