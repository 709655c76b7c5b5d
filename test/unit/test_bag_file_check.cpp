// The structural check of a rosbag 2.0 file before rosbag reads it (bag_file_check.h): the
// package's bags and the fuzz seeds (uncompressed, bz2, lz4) pass; every truncation, an unindexed
// bag, a wrong magic, an unknown compression, an index entry or chunk position that points
// nowhere and trailing bytes are refused with the byte offset of the record; the file variant
// names the file and agrees with the in-memory one.

#include "ceiling_lamp_nav/bag/bag_file_check.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

using namespace ceiling_lamp_nav;

namespace
{

std::string readAll(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string check(const std::string& bytes)
{
  return checkBagBytes(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
}

const std::string kSeeds = std::string(CLN_SOURCE_DIR) + "/fuzz/corpus/bag/";

//! Byte offset of the 8-byte value of header field `name` in the first record that has it.
std::size_t fieldValue(const std::string& bag, const std::string& name)
{
  const std::size_t at = bag.find(name + "=");
  EXPECT_NE(at, std::string::npos) << name;
  return at + name.size() + 1;
}

}  // namespace

TEST(BagFileCheck, PackageBagsAndSeedsPass)
{
  for (const std::string& p : { std::string(CLN_TEST_DATA_DIR) + "/replay_smoke.bag", kSeeds + "seed_none.bag",
                                kSeeds + "seed_bz2.bag", kSeeds + "seed_lz4.bag" })
  {
    const std::string bag = readAll(p);
    ASSERT_FALSE(bag.empty()) << p;
    EXPECT_EQ(check(bag), "") << p;
    EXPECT_EQ(checkBagFile(p), "") << p;
  }
}

TEST(BagFileCheck, EveryTruncationIsRefused)
{
  const std::string bag = readAll(kSeeds + "seed_none.bag");
  ASSERT_GT(bag.size(), 1000u);
  for (std::size_t n = 0; n < bag.size(); n += 97)
    EXPECT_NE(check(bag.substr(0, n)), "") << "first " << n << " bytes";
  EXPECT_NE(check(bag.substr(0, bag.size() - 1)), "");
}

TEST(BagFileCheck, NotABagAndUnindexed)
{
  EXPECT_NE(check("").find("not a rosbag 2.0 file"), std::string::npos);
  EXPECT_NE(check("#ROSBAG V1.2\n").find("not a rosbag 2.0 file"), std::string::npos);
  std::string bag = readAll(kSeeds + "seed_none.bag");
  const std::size_t index_pos = fieldValue(bag, "index_pos");
  bag.replace(index_pos, 8, std::string(8, '\0'));
  const std::string why = check(bag);
  EXPECT_NE(why.find("not indexed"), std::string::npos) << why;
  EXPECT_NE(why.find("record at byte 13"), std::string::npos) << why;
}

TEST(BagFileCheck, UnknownCompressionIsNamed)
{
  std::string bag = readAll(kSeeds + "seed_none.bag");
  const std::size_t at = bag.find("compression=none");
  ASSERT_NE(at, std::string::npos);
  bag.replace(at + 12, 4, "zzzz");
  EXPECT_NE(check(bag).find("compression 'zzzz'"), std::string::npos) << check(bag);
}

TEST(BagFileCheck, PointersThatLeadNowhereAreRefused)
{
  const std::string good = readAll(kSeeds + "seed_none.bag");
  // a chunk info's chunk_pos one byte off
  std::string bag = good;
  const std::size_t pos = fieldValue(bag, "chunk_pos");
  ++bag[pos];
  EXPECT_NE(check(bag).find("where no chunk is"), std::string::npos) << check(bag);
  // the first index entry's offset one byte off (the seed's writer, Python rosbag, puts op first in
  // a record header: header length, then the field "op=\x04"; the data follows the header and the
  // data length, 12-byte entries, time then offset)
  bag = good;
  const std::size_t op = bag.find(std::string("\x04\0\0\0op=\x04", 8));
  ASSERT_NE(op, std::string::npos);
  const std::size_t start = op - 4;
  const uint32_t header_len = static_cast<uint8_t>(bag[start]) | (static_cast<uint8_t>(bag[start + 1]) << 8);
  const std::size_t data = start + 4 + header_len + 4;
  ASSERT_LT(data + 12, bag.size());
  ++bag[data + 8];
  EXPECT_NE(check(bag).find("which is no message"), std::string::npos) << check(bag);
  // bytes after the index
  EXPECT_NE(check(good + "x").find("bytes after the index"), std::string::npos);
}

TEST(BagFileCheck, FileVariantNamesTheFile)
{
  const std::string path = testing::TempDir() + "cln_bag_check_test.bag";
  {
    std::ofstream out(path, std::ios::binary);
    const std::string bag = readAll(kSeeds + "seed_none.bag");
    out << bag.substr(0, bag.size() / 2);
  }
  const std::string why = checkBagFile(path);
  EXPECT_EQ(why.rfind(path + ": ", 0), 0u) << why;
  EXPECT_EQ(why, path + ": " + check(readAll(path)));
  std::remove(path.c_str());
  EXPECT_EQ(checkBagFile(path), path + ": cannot read");
}
