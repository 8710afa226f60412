#include "hitflux/sim/replay.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "hitflux/sim/data_files.hpp"
#include "hitflux/sim/experiment.hpp"

namespace hitflux::sim {

namespace {

/// JSON number (%.7g, deterministic), null for NaN/Inf.
void number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.7g", v == 0.0 ? 0.0 : v);
  out += buffer;
}

void vector(std::string& out, const double* v, int n) {
  out += '[';
  for (int i = 0; i < n; ++i) {
    if (i) out += ',';
    number(out, v[i]);
  }
  out += ']';
}

void vector3(std::string& out, const Eigen::Vector3d& v) { vector(out, v.data(), 3); }

void string(std::string& out, const std::string& s) {
  out += '"';
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
      out += buffer;
    } else {
      out += c;
    }
  }
  out += '"';
}

template <class F>
void series(std::string& out, const char* name, const std::vector<ReplayData::Frame>& frames,
            F&& value) {
  out += ",\n    \"";
  out += name;
  out += "\": [";
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (k) out += ',';
    value(out, frames[k]);
  }
  out += ']';
}

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("viewer: cannot read " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Replaces the line holding exactly `placeholder` (with surrounding blanks) by `text`.
void substitute(std::string& page, const std::string& placeholder, const std::string& text) {
  const std::size_t at = page.find(placeholder);
  if (at == std::string::npos) {
    throw std::runtime_error("viewer: the template has no " + placeholder + " placeholder");
  }
  page.replace(at, placeholder.size(), text);
}

}  // namespace

std::string replay_json(const ReplayData& r) {
  std::string out;
  out.reserve(std::size_t{256} * 1024);
  out += "{\"format\": \"hitflux-replay\", \"version\": 1,\n  \"robot\": ";
  string(out, r.robot);
  out += ", \"title\": ";
  string(out, r.title);
  out += ", \"frame_rate\": ";
  number(out, kReplayFrameRate);
  out += ",\n  \"links\": [";
  for (std::size_t i = 0; i < r.link_names.size(); ++i) {
    out += i ? ", {\"name\": " : "{\"name\": ";
    string(out, r.link_names[i]);
    out += ", \"radius\": ";
    number(out, r.link_radii[i]);
    out += '}';
  }
  out += "],\n  \"striker\": ";
  if (r.striker.shape == StrikerSpec::Shape::kSphere) {
    out += "{\"shape\": \"sphere\", \"radius\": ";
    number(out, r.striker.radius);
  } else {
    out += "{\"shape\": \"block\", \"size\": ";
    vector3(out, r.striker.size);
  }
  out += "},\n  \"table\": {\"size\": ";
  vector3(out, r.table.size);
  out += ", \"position\": ";
  vector3(out, r.table.position);
  out += "},\n  \"boxes\": [";
  for (std::size_t b = 0; b < r.box_sizes.size(); ++b) {
    out += b ? ", {\"size\": " : "{\"size\": ";
    vector3(out, r.box_sizes[b]);
    out += '}';
  }
  out += "],\n  \"hitting_line\": {\"point\": ";
  vector3(out, r.line_point);
  out += ", \"direction\": ";
  vector3(out, r.line_direction);
  out += "},\n  \"contact\": ";
  if (r.contact_frame >= 0) {
    out += "{\"frame\": " + std::to_string(r.contact_frame) + ", \"time\": ";
    number(out, r.contact_time);
    out += '}';
  } else {
    out += "null";
  }
  out += ",\n  \"frames\": {\n    \"time\": [";
  for (std::size_t k = 0; k < r.frames.size(); ++k) {
    if (k) out += ',';
    number(out, r.frames[k].time);
  }
  out += ']';
  using Frame = ReplayData::Frame;
  series(out, "link_points", r.frames, [](std::string& o, const Frame& f) {
    o += '[';
    for (std::size_t i = 0; i < f.link_points.size(); ++i) {
      if (i) o += ',';
      for (int c = 0; c < 3; ++c) {
        if (c) o += ',';
        number(o, f.link_points[i](c));
      }
    }
    o += ']';
  });
  series(out, "tool_quaternion", r.frames, [](std::string& o, const Frame& f) {
    const double q[4] = {f.tool.w(), f.tool.x(), f.tool.y(), f.tool.z()};
    vector(o, q, 4);
  });
  series(out, "boxes", r.frames, [](std::string& o, const Frame& f) {
    o += '[';
    for (std::size_t b = 0; b < f.boxes.size(); ++b) {
      if (b) o += ',';
      vector(o, f.boxes[b].data(), 7);
    }
    o += ']';
  });
  series(out, "virtual_end_effector", r.frames,
         [](std::string& o, const Frame& f) { vector3(o, f.virtual_end_effector); });
  series(out, "lambda_h", r.frames, [](std::string& o, const Frame& f) { number(o, f.lambda_h); });
  series(out, "effective_mass", r.frames,
         [](std::string& o, const Frame& f) { number(o, f.effective_mass); });
  series(out, "speed", r.frames, [](std::string& o, const Frame& f) { number(o, f.speed); });
  series(out, "flux", r.frames, [](std::string& o, const Frame& f) { number(o, f.flux); });
  bool any_stein = false;
  for (const Frame& f : r.frames) any_stein = any_stein || std::isfinite(f.stein);
  if (any_stein) {
    series(out, "stein_divergence", r.frames,
           [](std::string& o, const Frame& f) { number(o, f.stein); });
  } else {
    out += ",\n    \"stein_divergence\": null";
  }
  out += "\n  }\n}\n";
  return out;
}

void write_replay(const ReplayData& replay, const std::filesystem::path& path) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << replay_json(replay);
  if (!out) throw std::runtime_error("cannot write replay " + path.string());
}

void write_replay(const Scenario& s, const HitRun& run, const std::filesystem::path& path) {
  with_robot(s.robot, [&]<class Robot>(std::type_identity<Robot>) {
    write_replay(make_replay<Robot>(s, run), path);
  });
}

std::string replay_file_name(const std::string& source) {
  std::string out;
  for (const char c : source) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '-' || c == '_';
    if (keep) {
      out += c;
    } else if (!out.empty() && out.back() != '_') {
      out += '_';
    }
  }
  while (!out.empty() && (out.back() == '_' || out.back() == '.')) out.pop_back();
  return out.empty() ? "run" : out;
}

bool viewer_built() noexcept { return HITFLUX_SIM_VIEWER_BUILT != 0; }

std::filesystem::path viewer_file(std::string_view name) {
  return data_file(std::filesystem::path("viewer") / name);
}

std::string viewer_html(const std::vector<std::string>& replay_jsons) {
  if (replay_jsons.empty() || replay_jsons.size() > 2) {
    throw std::runtime_error("viewer: one or two replays, got " +
                             std::to_string(replay_jsons.size()));
  }
  const std::filesystem::path three_module = viewer_file("three.module.min.js");
  const std::filesystem::path script = viewer_file("viewer.js");
  std::string page = file_text(viewer_file("viewer.html.in"));
  std::string replays = "[";
  for (std::size_t i = 0; i < replay_jsons.size(); ++i) {
    if (i) replays += ",\n";
    replays += replay_jsons[i];
  }
  replays += "]";
  // The texts go into <script> elements, which "</script" would close and "<!--" would
  // confuse: in the JSON every '<' (only inside strings) becomes \u003c; the modules must not
  // contain either sequence (the same rules as viewer/build_html.mjs).
  std::string json;
  json.reserve(replays.size());
  for (const char c : replays) {
    if (c == '<') {
      json += "\\u003c";
    } else {
      json += c;
    }
  }
  const auto module_text = [](const std::filesystem::path& path) {
    std::string text = file_text(path);
    std::string lower = text;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (lower.find("</script") != std::string::npos || lower.find("<!--") != std::string::npos) {
      throw std::runtime_error("viewer: " + path.string() +
                               " contains </script or <!--, which cannot be embedded");
    }
    return text;
  };
  substitute(page, "/*@REPLAYS@*/", json);
  substitute(page, "/*@THREE_MODULE@*/", module_text(three_module));
  substitute(page, "/*@VIEWER@*/", module_text(script));
  return page;
}

void write_viewer_page(const std::filesystem::path& path,
                       const std::vector<std::string>& replay_jsons) {
  const std::string page = viewer_html(replay_jsons);
  std::ofstream out(path, std::ios::binary);
  out << page;
  if (!out) throw std::runtime_error("cannot write the viewer page " + path.string());
}

}  // namespace hitflux::sim
