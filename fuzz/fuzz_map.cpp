//! @file fuzz_map.cpp
//! @brief libFuzzer target: the map loader and validator (loadMapFromString) on arbitrary text;
//! a map it accepts goes through the derived indices and the graph queries.

#include "ceiling_lamp_nav/map/map_queries.h"
#include "ceiling_lamp_nav/map/topological_map.h"

#include <cstdint>
#include <string>

using namespace ceiling_lamp_nav;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  const std::string text(reinterpret_cast<const char*>(data), size);
  MapLoadResult r = loadMapFromString(text, "fuzz_map.yaml");
  if (!r.ok())
    return 0;
  const TopologicalMap map = *r.map;
  MapQueries q(std::move(*r.map));
  const int n = static_cast<int>(map.nodes.size());
  if (n > 0)
  {
    q.shortestPath(0, n - 1);
    const MapNode& a = map.nodes.front();
    q.locate(a.x, a.y);
    q.nearestLamp(a.x, a.y);
    q.lampsNear(a.x, a.y, 3.0);
    q.nearestEdge(a.x + 0.3, a.y - 0.2);
  }
  return 0;
}
