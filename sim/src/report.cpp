#include "hitflux/sim/report.hpp"

#include <cstdlib>
#include <fstream>
#include <numbers>
#include <stdexcept>

namespace hitflux::sim {

void write_trajectory_csv(const HitRun& run, const Eigen::Vector3d& h,
                          const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path.string());
  std::fprintf(f,
               "time_s,tool_x_m,tool_y_m,tool_z_m,tool_vx_mps,tool_vy_mps,tool_vz_mps,tool_speed_"
               "along_h_mps,"
               "lambda_h_kg,flux_mps,commanded_speed_mps,box_x_m,box_y_m,box_z_m,box_vx_mps,box_vy_"
               "mps,box_vz_mps,"
               "box_speed_along_h_mps,max_effort_ratio,after_contact");
  const std::size_t joints = run.samples.empty() ? 0 : run.samples.front().q.size();
  for (std::size_t i = 0; i < joints; ++i) std::fprintf(f, ",q%zu_rad", i + 1);
  for (std::size_t i = 0; i < joints; ++i) std::fprintf(f, ",qd%zu_radps", i + 1);
  std::fprintf(f, "\n");
  for (const HitSample& s : run.samples) {
    std::fprintf(f,
                 "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%"
                 ".9g,%.9g,%.9g,%d",
                 s.time, s.tool.x(), s.tool.y(), s.tool.z(), s.tool_velocity.x(),
                 s.tool_velocity.y(), s.tool_velocity.z(), s.tool_velocity.dot(h),
                 s.directional_inertia, s.flux, s.commanded_speed, s.box.x(), s.box.y(), s.box.z(),
                 s.box_velocity.x(), s.box_velocity.y(), s.box_velocity.z(), s.box_velocity.dot(h),
                 s.max_effort_ratio, s.after_contact ? 1 : 0);
    for (const double v : s.q) std::fprintf(f, ",%.9g", v);
    for (const double v : s.qd) std::fprintf(f, ",%.9g", v);
    std::fprintf(f, "\n");
  }
  if (std::fclose(f) != 0) throw std::runtime_error("cannot finish writing " + path.string());
}

std::string plot_trajectory(const std::filesystem::path& csv, const HitSummary& summary,
                            const std::filesystem::path& png) {
  const std::filesystem::path script = png.string() + ".gp";
  {
    std::ofstream gp(script);
    if (!gp) return "cannot write " + script.string();
    gp << "set terminal pngcairo size 1000,1100 font 'sans,10'\n"
       << "set output '" << png.string() << "'\n"
       << "set datafile separator ','\n"
       << "set key autotitle columnhead top left\n"
       << "set grid\n"
       << "set multiplot layout 3,1 title 'hitflux: simulated hit, desired flux "
       << summary.desired_flux << " m/s, box " << summary.object_mass
       << " kg, e = " << summary.restitution << "'\n";
    if (summary.contact) {
      gp << "set arrow 1 from " << summary.contact_time << ", graph 0 to " << summary.contact_time
         << ", graph 1 nohead dashtype 2 linecolor 'gray'\n";
    }
    gp << "set ylabel 'speed along h (m/s)'\n"
       << "plot '" << csv.string()
       << "' using 1:8 with lines title 'end effector', '' using 1:10 with lines "
       << "title 'flux (eq. 7)', '' using 1:18 with lines title 'box', '' using 1:11 with lines "
          "dashtype 3 "
       << "title 'DS hitting speed (eq. 22)'\n"
       << "set ylabel 'lambda_h (kg)'\n"
       << "plot '" << csv.string()
       << "' using 1:9 with lines title 'directional inertia lambda_h'\n"
       << "set ylabel 'x (m)'\nset xlabel 'time (s)'\n"
       << "plot '" << csv.string()
       << "' using 1:2 with lines title 'tool x', '' using 1:12 with lines "
       << "title 'box x'\n"
       << "unset multiplot\n";
  }
  const std::string command = "gnuplot '" + script.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  if (status != 0)
    return "gnuplot failed (status " + std::to_string(status) + ") on " + script.string();
  return {};
}

void print_motion_limits(std::FILE* out, const HitSummary& s) {
  if (s.acceleration_limits.empty()) return;
  const auto joints = [&](const char* name, const char* unit, const std::vector<double>& v) {
    std::fprintf(out, "| %-46s | %-7s |", name, unit);
    for (const double x : v) std::fprintf(out, " %7.1f", x);
    std::fprintf(out, "\n");
  };
  std::fprintf(out, "\n| joint motion before contact                    | unit    |");
  for (std::size_t i = 0; i < s.acceleration_limits.size(); ++i)
    std::fprintf(out, " joint %zu", i + 1);
  std::fprintf(out, "\n|------------------------------------------------|---------|");
  for (std::size_t i = 0; i < s.acceleration_limits.size(); ++i) std::fprintf(out, "--------");
  std::fprintf(out, "\n");
  joints("commanded |qdd| peak", "rad/s^2", s.peak_command_acceleration);
  joints("  acceleration limit", "rad/s^2", s.acceleration_limits);
  joints("measured |qdd| peak", "rad/s^2", s.peak_joint_acceleration);
  joints("commanded |jerk| peak", "rad/s^3", s.peak_command_jerk);
  joints("  jerk limit", "rad/s^3", s.jerk_limits);
  std::fprintf(out, "| %-46s | %-7s | %7.3f\n", "max_effort_ratio (torque demand / effort)", "",
               s.max_effort_ratio_before_contact);
  std::fprintf(out, "| %-46s | %-7s | %7d %s\n", "motion faults (command beyond a limit)", "",
               s.motion_faults, s.first_motion_fault.c_str());
}

void print_summary(std::FILE* out, const Scenario& scenario, const HitSummary& s) {
  const auto row = [&](const char* name, const char* unit, double value) {
    std::fprintf(out, "| %-46s | %-5s | %10.4f |\n", name, unit, value);
  };
  std::fprintf(out, "\n| quantity                                       | unit  |      value |\n");
  std::fprintf(out, "|------------------------------------------------|-------|------------|\n");
  row("desired flux phi*", "m/s", s.desired_flux);
  if (!s.contact) {
    std::fprintf(out, "| no contact with the box within %.2f s of simulated time |\n",
                 scenario.duration);
    return;
  }
  const bool effective = s.impact_inertia == ImpactInertia::kEffectiveMass;
  row(effective ? "achieved flux phi (eq. 7, m_h, before contact)"
                : "achieved flux phi (eq. 7, lambda_h)",
      "m/s", s.achieved_flux);
  row("flux error (phi - phi*) / phi*", "%",
      100.0 * (s.achieved_flux - s.desired_flux) / s.desired_flux);
  row("effective mass m_h = 1/(h^T L^-1 h)", "kg", s.normal_effective_mass);
  row("lambda_h = h^T L h at impact (eq. 3)", "kg", s.directional_inertia);
  row("end-effector speed along h at impact", "m/s", s.tool_speed_along_h);
  row("end-effector speed |v_ee| at impact", "m/s", s.tool_speed);
  row("box mass m_o", "kg", s.object_mass);
  row("box mass the controller assumed", "kg", s.assumed_mass);
  row("restitution e", "", s.restitution);
  row("predicted box speed (1 + e) phi (eq. 6)", "m/s", s.predicted_box_speed);
  row("simulated post-impact box speed along h", "m/s", s.simulated_box_speed);
  row("simulated / predicted", "", s.simulated_box_speed / s.predicted_box_speed);
  row(effective ? "eq. 6 with lambda_h instead (paper's)" : "eq. 6 with m_h instead", "m/s",
      effective ? s.predicted_box_speed_directional : s.predicted_box_speed_normal);
  row("contact normal vs h", "deg", s.contact_normal_angle);
  row("contact point off the box's centre line", "mm", 1e3 * s.contact_offset);
  row("box spin after the contact step", "rad/s", s.box_spin);
  row("contact time", "s", s.contact_time);
  row("box travel (horizontal)", "m", s.box_travel);
  row("v^2 / (2 mu g) from the simulated speed", "m", s.predicted_travel);
  row("striker-box contact events", "", s.contact_events);
  if (scenario.striker.face_axis) {
    row("face normal vs h at contact (flat striker)", "deg",
        s.face_misalignment_at_contact * 180.0 / std::numbers::pi);
    row("largest face normal vs h on the hitting line", "deg",
        s.face_misalignment_on_line * 180.0 / std::numbers::pi);
  }
  std::fprintf(out,
               "| box final position                             | m     | (%.3f, %.3f, %.3f) %s\n",
               s.box_end.x(), s.box_end.y(), s.box_end.z(),
               s.box_left_table ? "left the table"
                                : (s.box_stopped ? "at rest" : "still moving at the end"));
  print_motion_limits(out, s);
}

}  // namespace hitflux::sim
