//! @file fuzz_error_map.cpp
//! @brief libFuzzer target: the grid error-map loader (loadErrorMap) on arbitrary file contents.
//! A map it accepts must validate and answer rawToIdeal / idealToRaw / idealCamera anywhere.

#include "ceiling_lamp_nav/vision/error_map.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <unistd.h>

using namespace ceiling_lamp_nav;

namespace
{

//! One scratch file per process (the loader reads a path).
const std::string& scratchPath()
{
  static const std::string path = "/tmp/cln_fuzz_error_map_" + std::to_string(getpid()) + ".yaml";
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  const std::string& path = scratchPath();
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f)
    std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size)
    std::abort();
  std::fclose(f);
  try
  {
    const ErrorMap m = loadErrorMap(path);
    if (!m.validate().empty())
      std::abort();  // the loader accepted a map that does not validate
    const double w = m.width, h = m.height;
    for (double u : { -1.0, 0.0, 0.5 * w, w - 1.0, w + 5.0 })
      for (double v : { -1.0, 0.0, 0.5 * h, h - 1.0, h + 5.0 })
      {
        const Point2d ideal = m.rawToIdeal(u, v);
        m.idealToRaw(ideal.x, ideal.y);
      }
    if (!m.idealCamera().validate().empty())
      std::abort();  // a valid map with an unusable ideal camera
  }
  catch (const std::runtime_error&)
  {
  }
  std::remove(path.c_str());
  return 0;
}
