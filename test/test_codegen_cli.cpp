// hitflux-codegen as users run it: deterministic output, and nothing written
// when the input is bad.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

int run(const std::string& args) {
  const std::string command = std::string(HITFLUX_CODEGEN_EXE) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Exit status of hitflux-codegen with `args`; its stdout goes to `output`.
int run_capturing(const std::string& args, std::string& output, const fs::path& log) {
  const std::string command =
      std::string(HITFLUX_CODEGEN_EXE) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(log, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  output = s.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(HITFLUX_TEST_SCRATCH_DIR) / name;
  fs::remove_all(dir);
  return dir;
}

}  // namespace

TEST_CASE("regeneration is byte-identical and matches the committed files") {
  const std::string robots = HITFLUX_ROBOTS_DIR;
  for (const std::string name : {"iiwa7", "iiwa14_pybullet", "testarm6"}) {
    const fs::path a = scratch("determinism_a_" + name);
    const fs::path b = scratch("determinism_b_" + name);
    REQUIRE(run(robots + "/" + name + ".urdf --output " + a.string()) == 0);
    REQUIRE(run(robots + "/" + name + ".urdf --output " + b.string()) == 0);
    for (const std::string& file : {"hitflux/robots/" + name + ".hpp", name + ".cpp"}) {
      const std::string first = slurp(a / file);
      CHECK(!first.empty());
      CHECK(first == slurp(b / file));
      CHECK(first == slurp(fs::path(HITFLUX_GENERATED_DIR) / name / file));
      CHECK(first.find("SHA-256") != std::string::npos);
    }
  }
}

TEST_CASE("a bad URDF leaves no output behind") {
  const std::string bad = HITFLUX_TEST_DATA_DIR;
  for (const std::string file : {"not_xml", "zero_mass", "loop", "too_many_dof", "non_unit_axis"}) {
    const fs::path out = scratch("bad_" + file);
    CHECK(run(bad + "/urdf/bad/" + file + ".urdf --base base --tip tip --name bad --output " +
              out.string()) == 1);
    CHECK((!fs::exists(out) || fs::is_empty(out)));
  }
}

TEST_CASE("command-line errors name the option") {
  const fs::path out = scratch("cli_errors");
  const std::string urdf = std::string(HITFLUX_ROBOTS_DIR) + "/iiwa7.urdf";
  CHECK(run(urdf) == 1);
  CHECK(run(urdf + " --output " + out.string() + " --tool-xyz 0 nan 0") == 1);
  CHECK(run(urdf + " --output " + out.string() + " --name 9lives") == 1);
  CHECK(run(urdf + " --output " + out.string() + " --tip no_such_link") == 1);
  CHECK((!fs::exists(out) || fs::is_empty(out)));
}

TEST_CASE("every URDF of the front end's fuzz corpus gives both files or none") {
  // Inputs of test/fuzz/fuzz_urdf_front_end: a line "BASE TIP", then the URDF.
  int written = 0, refused = 0;
  for (const std::string set : {"corpus", "regressions"}) {
    const fs::path dir = fs::path(HITFLUX_FUZZ_DIR) / set / "fuzz_urdf_front_end";
    if (!fs::exists(dir)) continue;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string bytes = slurp(entry.path());
      const std::size_t eol = bytes.find('\n');
      const std::string header = bytes.substr(0, eol);
      const std::size_t space = header.find(' ');
      const std::string base = header.substr(0, space);
      const std::string tip = space == std::string::npos ? "" : header.substr(space + 1);
      // Link names go through the shell: only plain ones (the others are the fuzz target's).
      const auto plain = [](const std::string& s) {
        return !s.empty() && s.find_first_not_of(
                                 "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                 "0123456789_-") == std::string::npos;
      };
      if (!plain(base) || !plain(tip)) continue;
      const fs::path work = scratch("all_or_nothing");
      fs::create_directories(work);
      {
        std::ofstream urdf(work / "robot.urdf", std::ios::binary);
        urdf << (eol == std::string::npos ? "" : bytes.substr(eol + 1));
      }
      const fs::path out = work / "out";
      const int status = run((work / "robot.urdf").string() + " --base " + base + " --tip " + tip +
                             " --name fuzzed --output " + out.string());
      INFO(entry.path().string());
      if (status == 0) {
        ++written;
        CHECK(!slurp(out / "hitflux" / "robots" / "fuzzed.hpp").empty());
        CHECK(slurp(out / "fuzzed.cpp").find("#include \"hitflux/robots/fuzzed.hpp\"") !=
              std::string::npos);
        int files = 0;
        for (const auto& e : fs::recursive_directory_iterator(out)) files += e.is_regular_file();
        CHECK(files == 2);
      } else {
        ++refused;
        CHECK(status == 1);
        CHECK((!fs::exists(out) || fs::is_empty(out)));
      }
    }
  }
  MESSAGE(written << " corpus URDFs generated, " << refused << " refused");
  CHECK(written > 0);
  CHECK(refused > 0);
}

TEST_CASE("the tool names the config file it read and each value the command line replaced") {
  const std::string robots = HITFLUX_ROBOTS_DIR;
  const fs::path out = scratch("config_report");
  fs::create_directories(out);
  std::string text;
  REQUIRE(run_capturing(robots + "/iiwa7.urdf --output " + (out / "beside").string(), text,
                        out / "beside.log") == 0);
  CHECK(text.find("hitflux-codegen: read config file '" + robots +
                  "/iiwa7.codegen' (beside the URDF)\n") != std::string::npos);
  CHECK(text.find("overrides") == std::string::npos);

  REQUIRE(run_capturing(robots + "/iiwa7.urdf --tip iiwa7_link_7 --tool-xyz 0 0 0.05 --name arm "
                                 "--output " + (out / "override").string(),
                        text, out / "override.log") == 0);
  CHECK(text.find("hitflux-codegen: --tip iiwa7_link_7 overrides tip = iiwa7_tool of config "
                  "file '" + robots + "/iiwa7.codegen'\n") != std::string::npos);
  CHECK(text.find("hitflux-codegen: --tool-xyz 0 0 0.05 overrides tool_xyz = 0 0 0 of config "
                  "file") != std::string::npos);
  CHECK(text.find("--name arm overrides name = iiwa7") != std::string::npos);
  // The command line wins, and the default namespace follows the name used.
  const std::string header = slurp(out / "override" / "hitflux" / "robots" / "arm.hpp");
  CHECK(header.find("kTipLink = \"iiwa7_link_7\"") != std::string::npos);
  CHECK(header.find("kToolXyz = {0.0, 0.0, 0.05}") != std::string::npos);
  CHECK(header.find("namespace hitflux::robots::arm {") != std::string::npos);

  // A URDF with no config beside it says so.
  fs::copy_file(robots + "/iiwa7.urdf", out / "lonely.urdf");
  REQUIRE(run_capturing((out / "lonely.urdf").string() + " --base iiwa7_link_0 --tip iiwa7_tool "
                        "--output " + (out / "lonely").string(),
                        text, out / "lonely.log") == 0);
  CHECK(text.find("hitflux-codegen: no config file ('" + (out / "lonely.codegen").string() +
                  "' does not exist)\n") != std::string::npos);
}

TEST_CASE("the tool prints each rotation value it snapped") {
  const fs::path out = scratch("snap_report");
  std::string text;
  REQUIRE(run_capturing(std::string(HITFLUX_ROBOTS_DIR) + "/iiwa14_pybullet.urdf --output " +
                            out.string(),
                        text, fs::path(HITFLUX_TEST_SCRATCH_DIR) / "snap_report.log") == 0);
  CHECK(text.find("hitflux-codegen: snapped joint 'iiwa14_joint_2' origin rotation (1, 1): "
                  "-4.8965276278067904e-12 -> 0\n") != std::string::npos);
}
