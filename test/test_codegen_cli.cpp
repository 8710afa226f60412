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
    for (const std::string ext : {".hpp", ".cpp"}) {
      const std::string first = slurp(a / (name + ext));
      CHECK(!first.empty());
      CHECK(first == slurp(b / (name + ext)));
#if defined(HITFLUX_REFERENCE_GENERATOR)
      CHECK(first == slurp(fs::path(HITFLUX_GENERATED_DIR) / name / (name + ext)));
#endif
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
        CHECK(!slurp(out / "fuzzed.hpp").empty());
        CHECK(slurp(out / "fuzzed.cpp").find("namespace") != std::string::npos);
        CHECK(std::distance(fs::directory_iterator(out), fs::directory_iterator()) == 2);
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
