// hitflux-feasibility-reference OUT.csv: recomputes the random-seed IK reference of
// test_feasibility (10,000 seeds on iiwa14_pybullet, see support/random_seed_ik.hpp) and writes
// it to OUT.csv. Run through the opt-in target hitflux_feasibility_reference, which rewrites
// test/data/feasibility_reference_iiwa14_pybullet.csv.
#include <cstdio>
#include <exception>

#include "hitflux/robots/iiwa14_pybullet.hpp"
#include "support/random_seed_ik.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: hitflux-feasibility-reference OUT.csv\n");
    return 2;
  }
  try {
    using Robot = hitflux::robots::iiwa14_pybullet::Robot;
    const hitflux::Model<Robot> model;
    const auto r = hitflux::test::random_seed_reference(
        model, hitflux::test::kReferenceHitPoint, hitflux::test::kReferenceDirection,
        hitflux::test::kReferenceSeeds, hitflux::test::kReferenceRngSeed);
    hitflux::test::write_reference(argv[1], r);
    std::printf("%d of %d seeds reached x*, best lambda_h %.6f kg; wrote %s\n", r.reached,
                r.seeds, r.best_directional_inertia, argv[1]);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hitflux-feasibility-reference: %s\n", e.what());
    return 1;
  }
}
