// hitflux-codegen: URDF -> straight-line C++ model of one serial chain.
//
//   hitflux-codegen ROBOT.urdf --output DIR [--config FILE] [--name NAME]
//                   [--namespace NS] [--base LINK] [--tip LINK]
//                   [--tool-xyz X Y Z] [--tool-rpy R P Y]
//
// Defaults come from the config file (--config, else ROBOT.codegen next to the
// URDF); command-line options take precedence over it. Prints on stdout which
// config file was read, each config value a command-line option replaced and
// each rotation value the front end snapped. Writes DIR/hitflux/robots/NAME.hpp
// and DIR/NAME.cpp, or nothing at all on any error (exit status 1, message on
// stderr).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "chain_description.hpp"
#include "codegen_config.hpp"
#include "emit.hpp"
#include "version.hpp"

namespace fs = std::filesystem;
using hitflux::codegen::ModelError;

namespace {

double parse_number(const std::string& option, const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v)) {
    throw ModelError("option " + option + ": '" + text + "' is not a finite number");
  }
  return v;
}

bool is_identifier(const std::string& s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  for (const char c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  }
  return true;
}

void write_atomically(const std::vector<std::pair<fs::path, std::string>>& files) {
  std::vector<fs::path> temporaries;
  try {
    for (const auto& [path, text] : files) {
      fs::path tmp = path;
      tmp += ".tmp";
      temporaries.push_back(tmp);
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out << text;
      out.close();
      if (!out) throw ModelError("cannot write '" + tmp.string() + "'");
    }
    for (std::size_t i = 0; i < files.size(); ++i) fs::rename(temporaries[i], files[i].first);
  } catch (...) {
    std::error_code ignored;
    for (const fs::path& tmp : temporaries) fs::remove(tmp, ignored);
    throw;
  }
}

int run(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  std::string urdf;
  std::string output;
  std::string config_path;
  std::string name, cpp_namespace, base, tip;
  bool have_xyz = false, have_rpy = false;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();
  std::string xyz_text, rpy_text;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const std::string& option) -> std::string {
      if (i + 1 >= args.size()) throw ModelError("option " + option + " needs a value");
      return args[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << "usage: hitflux-codegen ROBOT.urdf --output DIR [--config FILE] [--name NAME]\n"
                   "       [--namespace NS] [--base LINK] [--tip LINK] [--tool-xyz X Y Z]\n"
                   "       [--tool-rpy R P Y]\n";
      return 0;
    } else if (a == "--version") {
      std::cout << "hitflux-codegen " << hitflux::codegen::kGeneratorVersion << "\n";
      return 0;
    } else if (a == "--output") {
      output = value(a);
    } else if (a == "--config") {
      config_path = value(a);
    } else if (a == "--name") {
      name = value(a);
    } else if (a == "--namespace") {
      cpp_namespace = value(a);
    } else if (a == "--base") {
      base = value(a);
    } else if (a == "--tip") {
      tip = value(a);
    } else if (a == "--tool-xyz" || a == "--tool-rpy") {
      Eigen::Vector3d& v = a == "--tool-xyz" ? xyz : rpy;
      std::string& text = a == "--tool-xyz" ? xyz_text : rpy_text;
      text.clear();
      for (int k = 0; k < 3; ++k) {
        const std::string number = value(a);
        v(k) = parse_number(a, number);
        text += (k == 0 ? "" : " ") + number;
      }
      (a == "--tool-xyz" ? have_xyz : have_rpy) = true;
    } else if (!a.empty() && a[0] == '-') {
      throw ModelError("unknown option '" + a + "' (see --help)");
    } else if (urdf.empty()) {
      urdf = a;
    } else {
      throw ModelError("more than one URDF given ('" + urdf + "', '" + a + "')");
    }
  }
  if (urdf.empty()) throw ModelError("no URDF file given (see --help)");
  if (output.empty()) throw ModelError("no --output directory given");

  // The config file: --config, else ROBOT.codegen beside the URDF if there is
  // one. Command-line values take precedence over it, and each one that
  // replaces a value of the file is reported.
  hitflux::codegen::CodegenConfig config;
  const bool config_given = !config_path.empty();
  const fs::path next_to_urdf = fs::path(urdf).replace_extension(".codegen");
  if (!config_given && fs::exists(next_to_urdf)) config_path = next_to_urdf.string();
  if (!config_path.empty()) {
    config = hitflux::codegen::read_codegen_config(config_path);
    std::cout << "hitflux-codegen: read config file '" << config_path << "'"
              << (config_given ? "" : " (beside the URDF)") << "\n";
  } else {
    std::cout << "hitflux-codegen: no config file ('" << next_to_urdf.string()
              << "' does not exist)\n";
  }
  auto report_override = [&](bool on_command_line, const char* key, const std::string& option,
                      const std::string& value) {
    if (!on_command_line) return;
    const auto it = config.given.find(key);
    if (it == config.given.end()) return;
    std::cout << "hitflux-codegen: " << option << " " << value << " overrides " << key << " = "
              << it->second << " of config file '" << config_path << "'\n";
  };
  report_override(!name.empty(), "name", "--name", name);
  report_override(!base.empty(), "base", "--base", base);
  report_override(!tip.empty(), "tip", "--tip", tip);
  report_override(have_xyz, "tool_xyz", "--tool-xyz", xyz_text);
  report_override(have_rpy, "tool_rpy", "--tool-rpy", rpy_text);
  report_override(!cpp_namespace.empty(), "namespace", "--namespace", cpp_namespace);
  if (!name.empty()) {
    config.name = name;
    // The default namespace follows the name actually used.
    if (config.given.count("namespace") == 0) config.cpp_namespace.clear();
  }
  if (!base.empty()) config.chain.base_link = base;
  if (!tip.empty()) config.chain.tip_link = tip;
  if (have_xyz) config.chain.tool_xyz = xyz;
  if (have_rpy) config.chain.tool_rpy = rpy;
  if (!cpp_namespace.empty()) config.cpp_namespace = cpp_namespace;
  if (config.name.empty()) config.name = fs::path(urdf).stem().string();
  if (!is_identifier(config.name)) {
    throw ModelError("robot name '" + config.name + "' is not a C++ identifier (use --name)");
  }
  if (config.cpp_namespace.empty()) config.cpp_namespace = "hitflux::robots::" + config.name;
  if (config.chain.base_link.empty() || config.chain.tip_link.empty()) {
    throw ModelError("base and tip links must be given (--base/--tip or a config file)");
  }

  const hitflux::codegen::ChainDescription chain = hitflux::codegen::load_chain(urdf, config.chain);
  for (const std::string& snap : chain.snapped) {
    std::cout << "hitflux-codegen: snapped " << snap << "\n";
  }
  hitflux::codegen::EmitOptions options;
  options.name = config.name;
  options.cpp_namespace = config.cpp_namespace;
  options.urdf_file_name = fs::path(urdf).filename().string();
  options.chain = config.chain;
  for (const auto& [key, limits] :
       {std::pair{"acceleration_limits", &config.acceleration_limits},
        std::pair{"jerk_limits", &config.jerk_limits}}) {
    if (limits->empty()) {
      std::cout << "hitflux-codegen: no " << key
                << " in the config: the generated bound is +inf (none)\n";
    } else if (limits->size() != chain.joints.size()) {
      throw ModelError("config '" + config_path + "': " + key + " has " +
                       std::to_string(limits->size()) + " numbers, the chain has " +
                       std::to_string(chain.joints.size()) + " joints");
    }
  }
  options.acceleration_limits = config.acceleration_limits;
  options.jerk_limits = config.jerk_limits;
  const hitflux::codegen::GeneratedFiles files = hitflux::codegen::emit_robot(chain, options);

  const fs::path dir(output);
  const fs::path header = dir / "hitflux" / "robots" / (config.name + ".hpp");
  const fs::path source = dir / (config.name + ".cpp");
  fs::create_directories(header.parent_path());
  write_atomically({{header, files.header}, {source, files.source}});
  std::cout << "hitflux-codegen: " << chain.joints.size() << "-DoF chain '" << chain.base_link
            << "' -> '" << chain.tip_link << "' written to " << header.string() << " and "
            << source.string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "hitflux-codegen: error: " << e.what() << "\n";
    return 1;
  }
}
