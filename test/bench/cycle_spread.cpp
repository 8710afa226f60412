// Instruction count of one controller cycle (HittingController<iiwa7>::step) per state, under
// callgrind: each step runs alone in a counted region and is dumped on its own, the dump named
// SET:command or SET:failed after the state's set and the step's status tier, so the dumps give
// one count per state and where it came from (instruction_counts.sh prints per mode min, median,
// max, max/min over the steps that gave a command, the set of the max, and the failed steps' max).
// Outside valgrind the client requests do nothing; with --print the program writes every
// state's command in hexadecimal floating point instead, to compare the outputs of two builds
// bitwise.
//   hitflux-cycle-spread MODE [--limit-motion] [--face] [--print]
//   MODE: ik increasing specific qp baseline; --limit-motion turns on the hit's joint
//   acceleration and jerk shaping (HittingControllerConfig::limit_motion); --face, a flat
//   striker's orientation task (face_axis, the tool's z axis).
// The states: the sets of timing_states.hpp, 1,000 random configurations, 100 near q_m and
// 1,000 along closed-loop hits (two runs from 0.3 and 0.36 rad below the test suite's start
// configuration), then the fuzz corpus: every iiwa7 input of test/fuzz/corpus/fuzz_controller
// and test/fuzz/regressions/fuzz_controller decoded as fuzz_controller decodes it
// (controller_input.hpp, its own configuration and controller), each state it steps with (q,
// qd, dt; hostile values included) stepped again in order on this controller after a restart.
// The hit: sample_controller_config (test/support/robots.hpp).
#include <valgrind/callgrind.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/controller_input.hpp"
#include "hitflux/hitting_controller.hpp"
#include "support/robots.hpp"
#include "timing_states.hpp"

namespace {

using Robot = hitflux::test::Iiwa7;
using hitflux::timing::StateSet;

struct FuzzState {
  hitflux::RobotState<Robot> state;
  double dt;
};

/// The iiwa7 states fuzz_controller steps with, over every input file of `dirs` (sorted by name).
std::vector<std::vector<FuzzState>> fuzz_corpus_states(const std::vector<std::string>& dirs) {
  std::vector<std::filesystem::path> files;
  for (const auto& dir : dirs) {
    if (!std::filesystem::is_directory(dir)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.is_regular_file()) files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<std::vector<FuzzState>> inputs;
  for (const auto& file : files) {
    std::ifstream stream(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(stream)),
                            std::istreambuf_iterator<char>());
    hitflux::fuzz::FuzzInput in(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                bytes.size());
    if (in.flag()) continue;  // testarm6
    hitflux::HittingController<Robot> controller(hitflux::fuzz::model<Robot>());
    std::vector<FuzzState> states;
    static_cast<void>(hitflux::fuzz::run_controller_steps(
        in, controller,
        [&](const hitflux::RobotState<Robot>& state, double dt,
            hitflux::JointCommand<Robot>& command) {
          states.push_back({state, dt});
          return controller.step(state, dt, command);
        }));
    if (!states.empty()) inputs.push_back(std::move(states));
  }
  return inputs;
}

struct Run {
  hitflux::HittingController<Robot>& controller;
  bool print = false;
  long index = 0;
  int failures = 0;

  hitflux::Status cycle(const hitflux::RobotState<Robot>& state, double dt, StateSet set,
                        hitflux::JointCommand<Robot>& command) {
    if (set == StateSet::kUncounted) return controller.step(state, dt, command);
    CALLGRIND_TOGGLE_COLLECT;
    const hitflux::Status s = controller.step(state, dt, command);
    CALLGRIND_TOGGLE_COLLECT;
    // The dump's name: the set and whether the step gave a command or failed.
    char name[32];
    std::snprintf(name, sizeof name, "%s:%s", hitflux::timing::set_name(set),
                  hitflux::failed(s) ? "failed" : "command");
    CALLGRIND_DUMP_STATS_AT(name);
    failures += hitflux::failed(s);
    if (print) {
      std::printf("%ld %d %d", index, static_cast<int>(s), command.saturated_joints);
      for (int i = 0; i < Robot::kDof; ++i) std::printf(" %a", command.velocity(i));
      for (int i = 0; i < 3; ++i) std::printf(" %a", command.task_velocity(i));
      std::printf(" %a %a %a %a\n", command.directional_inertia, command.effective_mass,
                  command.impact_inertia, command.hitting_speed);
    }
    ++index;
    return s;
  }
};

}  // namespace

int main(int argc, char** argv) {
  const char* modes[] = {"ik", "increasing", "specific", "qp", "baseline"};
  const hitflux::ControlMode values[] = {
      hitflux::ControlMode::kInverseKinematics, hitflux::ControlMode::kIncreasingInertia,
      hitflux::ControlMode::kSpecificInertia, hitflux::ControlMode::kInertiaQp,
      hitflux::ControlMode::kHighSpeedBaseline};
  int mode = -1;
  for (int m = 0; m < 5 && argc >= 2; ++m) {
    if (std::strcmp(argv[1], modes[m]) == 0) mode = m;
  }
  bool print = false, limit_motion = false, face = false, known = true;
  for (int a = 2; a < argc; ++a) {
    if (std::strcmp(argv[a], "--print") == 0) {
      print = true;
    } else if (std::strcmp(argv[a], "--limit-motion") == 0) {
      limit_motion = true;
    } else if (std::strcmp(argv[a], "--face") == 0) {
      face = true;
    } else {
      std::fprintf(stderr, "%s: unknown option '%s'\n", argv[0], argv[a]);
      known = false;
    }
  }
  if (mode < 0 || !known) {
    std::fprintf(stderr,
                 "usage: %s MODE [--limit-motion] [--face] [--print]\n"
                 "  MODE: ik increasing specific qp baseline\n",
                 argv[0]);
    return 2;
  }
  try {
    const auto inputs = fuzz_corpus_states({HITFLUX_FUZZ_DIR "/corpus/fuzz_controller",
                                            HITFLUX_FUZZ_DIR "/regressions/fuzz_controller"});
    if (inputs.empty()) throw std::runtime_error("no iiwa7 input in the fuzz_controller corpus");
    auto config = hitflux::test::sample_controller_config(values[mode]);
    config.limit_motion = limit_motion;
    if (face) config.face_axis = Eigen::Vector3d::UnitZ();
    hitflux::Model<Robot> model;
    hitflux::HittingController<Robot> controller(model);
    hitflux::test::start_controller(controller, config);
    Run run{controller, print};
    Robot::JointVector start;
    start << 0.6, 0.3, 0.0, -1.8, 0.0, 1.0, 0.0;
    hitflux::timing::visit_states(
        controller, config, start, hitflux::timing::StateCounts{1000, 100, 1000},
        [&](const hitflux::RobotState<Robot>& s, hitflux::JointCommand<Robot>& c, StateSet set) {
          return run.cycle(s, 1e-3, set, c);
        });
    long fuzz_states = 0;
    hitflux::JointCommand<Robot> command;
    for (const auto& states : inputs) {
      hitflux::timing::restart(controller);
      for (const FuzzState& s : states) {
        static_cast<void>(run.cycle(s.state, s.dt, StateSet::kFuzzCorpus, command));
      }
      fuzz_states += static_cast<long>(states.size());
    }
    std::fprintf(print ? stderr : stdout,
                 "%s%s%s: %ld states counted (%ld from %zu fuzz corpus inputs), %d steps failed\n",
                 modes[mode], limit_motion ? "+limits" : "", face ? "+face" : "", run.index,
                 fuzz_states, inputs.size(), run.failures);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
}
