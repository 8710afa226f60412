// A compile-time set of generated robots (hitflux::robots::NAME::Robot types) and the dispatch
// from a scenario's robot name to its type. A program simulating its own robot names the type
// directly (run_hit<Robot>, parse_scenario<Robot>) or builds its own RobotSet.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace hitflux::sim {

template <class... Robots>
struct RobotSet {
  static_assert(sizeof...(Robots) > 0, "a robot set names at least one robot");

  /// Robot::kName of each, in order.
  static std::vector<std::string> name_list() { return {std::string(Robots::kName)...}; }

  /// "a, b, c": the robots' names, for messages.
  static std::string names() {
    std::string out;
    ((out += (out.empty() ? "" : ", ") + std::string(Robots::kName)), ...);
    return out;
  }

  static bool contains(std::string_view name) { return ((name == Robots::kName) || ...); }

  /// f(std::type_identity<Robot>{}) for the robot named `name`; std::invalid_argument listing
  /// the set's names when there is none.
  template <class F>
  static decltype(auto) visit(std::string_view name, F&& f) {
    return visit_from<F, Robots...>(name, f);
  }

 private:
  template <class F, class First, class... Rest>
  static decltype(auto) visit_from(std::string_view name, F& f) {
    if (name == First::kName) return f(std::type_identity<First>{});
    if constexpr (sizeof...(Rest) > 0) {
      return visit_from<F, Rest...>(name, f);
    } else {
      throw std::invalid_argument("robot '" + std::string(name) + "' is not one of " + names());
    }
  }
};

}  // namespace hitflux::sim
