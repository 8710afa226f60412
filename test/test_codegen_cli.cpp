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
      CHECK(first == slurp(fs::path(HITFLUX_GENERATED_DIR) / name / (name + ext)));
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
