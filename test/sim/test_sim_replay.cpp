// Replay files: a 5 s run's replay is under 2 MB, holds one frame per 1/50 s with the
// base, every joint origin and the tool point, places them where forward kinematics does, marks
// the contact frame, and is byte-identical on a second run.
#include <doctest/doctest.h>

#include <string>

#include "hitflux/sim/replay.hpp"
#include "hitflux/robots/iiwa7.hpp"

using Iiwa7 = hitflux::robots::iiwa7::Robot;

TEST_CASE("replay: 50 frames per second, link points from the chain, contact frame, < 2 MB") {
  hitflux::sim::Scenario s =
      hitflux::sim::load_scenario(std::string(HITFLUX_SIM_SCENARIO_DIR) + "/hit_default.toml");
  s.duration = 5.0;
  s.settle_speed = 0.0;  // never counts as stopped: the full 5 s
  const hitflux::sim::HitRun run = hitflux::sim::run_hit<Iiwa7>(s);
  REQUIRE(run.summary.contact);
  const hitflux::sim::ReplayData replay = hitflux::sim::make_replay<Iiwa7>(s, run);
  CHECK(replay.frames.size() == 250);
  CHECK(replay.link_radii.size() == 8);  // base -> joint 1, ..., joint 7 -> tool
  REQUIRE(replay.contact_frame > 0);
  CHECK(replay.frames[static_cast<std::size_t>(replay.contact_frame)].time >=
        run.summary.contact_time - 0.02);
  CHECK(replay.frames[static_cast<std::size_t>(replay.contact_frame - 1)].time <
        run.summary.contact_time);
  for (std::size_t k = 0; k < replay.frames.size(); k += 50) {
    const hitflux::sim::ReplayData::Frame& f = replay.frames[k];
    CHECK(f.time == doctest::Approx(0.02 * static_cast<double>(k)).epsilon(1e-9));
    REQUIRE(f.link_points.size() == 9);
    // The last link point is the tool point of the generated forward kinematics.
    const hitflux::sim::HitSample* sample = nullptr;
    for (const auto& x : run.samples) {
      if (x.time == f.time) sample = &x;
    }
    REQUIRE(sample != nullptr);
    CHECK((f.link_points.back() - sample->tool).norm() < 1e-9);
    CHECK((f.boxes.at(0).head<3>() - sample->box).norm() < 1e-12);
  }
  const std::string json = hitflux::sim::replay_json(replay);
  MESSAGE("5 s replay: " << json.size() << " bytes, " << replay.frames.size() << " frames");
  CHECK(json.size() < 2'000'000);
  CHECK(json.find("\"format\": \"hitflux-replay\", \"version\": 1") == 1);
  CHECK(json == hitflux::sim::replay_json(
                    hitflux::sim::make_replay<Iiwa7>(s, hitflux::sim::run_hit<Iiwa7>(s))));
  CHECK(hitflux::sim::replay_file_name("iiwa7 box (0.2, 0.33) start (-0.3, 0.6) planned") ==
        "iiwa7_box_0.2_0.33_start_-0.3_0.6_planned");
}
