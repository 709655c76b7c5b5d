//! @file fuzz_bag.cpp
//! @brief libFuzzer target: the bag replayer's validation of a bag (checkBagBytes, run before a
//! bag is handed to rosbag) on arbitrary files; the file variant (checkBagFile, which reads
//! record by record) must reach the same verdict. Seeds: small bags written by
//! fuzz/make_bag_seeds.py (uncompressed, bz2, lz4).

#include "ceiling_lamp_nav/bag/bag_file_check.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

using namespace ceiling_lamp_nav;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  const std::string in_memory = checkBagBytes(data, size);
  static const std::string path = "/tmp/cln_fuzz_bag_" + std::to_string(getpid()) + ".bag";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || (size > 0 && std::fwrite(data, 1, size, f) != size))
    std::abort();
  std::fclose(f);
  const std::string on_disk = checkBagFile(path);
  std::remove(path.c_str());
  if (in_memory.empty() != on_disk.empty())
    std::abort();  // the two readers disagree
  if (!on_disk.empty() && on_disk != path + ": " + in_memory)
    std::abort();  // same problem, named with the file
  return 0;
}
