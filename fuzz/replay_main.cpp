//! @file replay_main.cpp
//! @brief A main for a libFuzzer target built without libFuzzer (any compiler): calls
//! LLVMFuzzerTestOneInput once on every file given, or on every file of every directory given,
//! so that ctest replays the committed corpora (fuzz/corpus/<target>/) in the normal build.
//! Exit status 0 when every input ran; a crash or sanitizer report ends the process.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace
{

int runFile(const std::filesystem::path& path)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    std::fprintf(stderr, "fuzz replay: cannot read %s\n", path.c_str());
    return 1;
  }
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv)
{
  std::vector<std::filesystem::path> files;
  for (int i = 1; i < argc; ++i)
  {
    const std::filesystem::path p(argv[i]);
    if (std::filesystem::is_directory(p))
    {
      for (const auto& e : std::filesystem::directory_iterator(p))
        if (e.is_regular_file())
          files.push_back(e.path());
    }
    else
      files.push_back(p);
  }
  std::sort(files.begin(), files.end());
  if (files.empty())
  {
    std::fprintf(stderr, "fuzz replay: no input (usage: %s CORPUS_DIR_OR_FILE...)\n", argv[0]);
    return 1;
  }
  int failures = 0;
  for (const auto& f : files)
    failures += runFile(f);
  std::printf("fuzz replay: %zu inputs, %d unreadable\n", files.size(), failures);
  return failures == 0 ? 0 : 1;
}
