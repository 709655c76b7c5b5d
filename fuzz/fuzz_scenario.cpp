//! @file fuzz_scenario.cpp
//! @brief libFuzzer target: the scenario loader (loadScenarioFromString) on arbitrary text. Maps
//! and lenses are resolved against the source tree (CLN_FUZZ_SOURCE_DIR), so a scenario that
//! names maps/faculty.yaml loads it; every problem must come out as a ScenarioError.

#include "ceiling_lamp_nav/sim/scenario.h"

#include <cstdint>
#include <string>

using namespace ceiling_lamp_nav;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  const std::string text(reinterpret_cast<const char*>(data), size);
  try
  {
    const Scenario sc = loadScenarioFromString(text, "fuzz_scenario.yaml", CLN_FUZZ_SOURCE_DIR "/test/data",
                                               { CLN_FUZZ_SOURCE_DIR });
    scenarioOdometryParams(sc);
  }
  catch (const ScenarioError&)
  {
  }
  return 0;
}
