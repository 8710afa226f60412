// The placement commands of hitflux-plan (sim/plan_place.cpp).
#pragma once

#include <exception>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace hitflux::sim {

/// The whole of `text` as a number; std::invalid_argument naming `flag` otherwise.
inline double parse_number(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty()) {
    throw std::invalid_argument(flag + " '" + text + "' is not a number");
  }
  return value;
}

/// Comma-separated numbers (parse_number each).
inline std::vector<double> parse_list(const std::string& flag, const std::string& text) {
  std::vector<double> values;
  std::stringstream stream(text);
  std::string part;
  while (std::getline(stream, part, ',')) values.push_back(parse_number(flag, part));
  return values;
}

/// `hitflux-plan place ...`: plans one placing hit and runs it in the simulator.
int place_command(int argc, char** argv);
/// `hitflux-plan calibrate ...`: the hit-by-hit calibration loop over many targets.
int calibrate_command(int argc, char** argv);

}  // namespace hitflux::sim
