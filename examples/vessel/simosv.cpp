// A vessel file, a scenario and a table generated in memory from the vessel's layout, run through
// the DP loop: the four calls of docs/user-guide.md#your-own-vessel.
// Usage: simosv VESSEL.yaml SCENARIO.yaml [DURATION_S]
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>

#include "thrustlut/sim/vessel_dp.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s VESSEL.yaml SCENARIO.yaml [DURATION_S]\n", argv[0]);
    return 2;
  }
  try {
    using namespace thrustlut::sim;
    const Vessel vessel = LoadVessel(argv[1]);
    Scenario scenario = LoadScenario(argv[2]);
    if (argc > 3) scenario.duration = std::atof(argv[3]);
    const std::unique_ptr<GeneratedPlant> plant = GeneratePlant(vessel.layout);
    const std::unique_ptr<DpAllocator> allocator = MakeVesselAllocator("lut", plant->plant, vessel, scenario.control_dt);
    const VesselDpResult run = RunVesselDp(vessel, scenario, plant->plant, *allocator);
    const VesselMetrics& m = run.metrics;
    std::printf("vessel %s, scenario %s, %.0f s: rms x %.4f m, y %.4f m, psi %.5f rad, sector excess %s\n",
                m.vessel.c_str(), m.scenario.c_str(), scenario.duration, m.dp.rms_error[0], m.dp.rms_error[1],
                m.dp.rms_error[2], m.max_sector_excess_actual <= 1e-9 ? "none" : "SOME");
    return m.dp.diverged || m.max_sector_excess_actual > 1e-9 ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
}
