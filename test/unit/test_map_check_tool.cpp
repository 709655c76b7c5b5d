// check_map: exit codes and output of the built binary.

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace
{

struct ToolRun
{
  int status;
  std::string out, err;
};

std::string shellQuote(const std::string& s)
{
  std::string q = "'";
  for (char c : s)
    q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string slurp(const std::string& path)
{
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

//! The built tool (the test target depends on it): a missing binary is a failure, never a skip.
const std::string kTool = std::string(CLN_TOOL_DIR) + "/check_map";

//! Runs the check_map binary with `args`, capturing its exit status and both streams.
ToolRun run(const std::vector<std::string>& args)
{
  struct stat st;
  if (::stat(kTool.c_str(), &st) != 0)
  {
    ADD_FAILURE() << kTool << " is not built (the test depends on the check_map target)";
    return { -1, "", "" };
  }
  char tmpl[] = "/tmp/test_map_check_tool_run_XXXXXX";
  const char* d = mkdtemp(tmpl);
  if (!d)
  {
    ADD_FAILURE() << "cannot create a temporary directory";
    return { -1, "", "" };
  }
  const std::string dir = d, out = dir + "/out", err = dir + "/err";
  std::string cmd = shellQuote(kTool);
  for (const auto& a : args)
    cmd += " " + shellQuote(a);
  const int rc = std::system((cmd + " >" + out + " 2>" + err).c_str());
  ToolRun r{ WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, slurp(out), slurp(err) };
  std::remove(out.c_str());
  std::remove(err.c_str());
  ::rmdir(dir.c_str());
  return r;
}

std::vector<std::string> lines(const std::string& s)
{
  std::vector<std::string> v;
  std::istringstream in(s);
  std::string l;
  while (std::getline(in, l))
    v.push_back(l);
  return v;
}

//! Files in a fresh temporary directory, removed at the end.
class TempFiles
{
public:
  TempFiles()
  {
    char tmpl[] = "/tmp/test_map_check_tool_XXXXXX";
    const char* d = mkdtemp(tmpl);
    dir_ = d ? d : "/tmp";
  }
  ~TempFiles()
  {
    for (const auto& f : files_)
      std::remove(f.c_str());
    ::rmdir(dir_.c_str());
  }
  std::string write(const std::string& name, const std::string& text)
  {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    files_.push_back(path);
    return path;
  }

private:
  std::string dir_;
  std::vector<std::string> files_;
};

const std::string kFaculty = std::string(CLN_SOURCE_DIR) + "/maps/faculty.yaml";
const std::string kL = std::string(CLN_SOURCE_DIR) + "/maps/l_corridor.yaml";

}  // namespace

TEST(CheckMap, ValidMapsExitZeroWithOneSummaryLineEach)
{
  const ToolRun r = run({ kFaculty, kL });
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, kFaculty + ": 22 lamps, 10 nodes, 9 edges\n" + kL + ": 9 lamps, 3 nodes, 2 edges\n");
  EXPECT_EQ(r.err, "");
}

TEST(CheckMap, InvalidMapExitsOneWithEveryProblemOnStderr)
{
  TempFiles t;
  const std::string bad = t.write("bad.yaml", "ceiling_height: 2.9\nlamp_size: {length: 1.2, width: 0.3}\n"
                                              "lamps:\n  - {id: L01, x: 1, y: 0}\n  - {id: L01, x: 2, y: 0, yaw: 0}\n"
                                              "nodes:\n  - {id: a, type: hall, x: 0, y: 0}\nedges: []\n");
  const ToolRun r = run({ bad });
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "");
  const std::vector<std::string> expected = {
    bad + ": lamps[0] (L01): yaw: missing required key (line 4)",
    bad + ": lamps[1] (L01): id: duplicate id \"L01\", already used by lamps[0] (L01) (line 5)",
    bad + ": nodes[0] (a): type: unknown node type \"hall\" (expected one of corridor, t_junction, corner, "
          "end_corridor, door, room) (line 7)",
  };
  EXPECT_EQ(lines(r.err), expected);
}

TEST(CheckMap, EmptyNotYamlMissingAndMixed)
{
  TempFiles t;
  const std::string empty = t.write("empty.yaml", "");
  const std::string notyaml = t.write("notyaml.yaml", "lamps: [1,\n");
  const ToolRun r = run({ kL, empty, notyaml, "/nonexistent/map.yaml" });
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, kL + ": 9 lamps, 3 nodes, 2 edges\n");
  const std::vector<std::string> expected = {
    empty + ": file is empty",
    notyaml + ": not valid YAML: end of sequence flow not found at line 2, column 1",
    "/nonexistent/map.yaml: cannot open: No such file or directory",
  };
  EXPECT_EQ(lines(r.err), expected);
}

TEST(CheckMap, WarningsDoNotFail)
{
  TempFiles t;
  const std::string w = t.write("w.yaml", "ceiling_height: 2.9\nlamp_size: {length: 1.2, width: 0.3}\n"
                                          "lamps:\n  - {id: A, x: 5, y: 0, yaw: 0}\n  - {id: B, x: 1, y: 0, yaw: 0}\n"
                                          "nodes:\n  - {id: a, type: corridor, x: 0, y: 0}\n"
                                          "  - {id: b, type: corridor, x: 10, y: 0}\n"
                                          "edges:\n  - {from: a, to: b, lamps: [A, B]}\n");
  const ToolRun r = run({ w });
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, w + ": 2 lamps, 2 nodes, 1 edges\n");
  ASSERT_EQ(lines(r.err).size(), 1u) << r.err;
  EXPECT_EQ(lines(r.err)[0].rfind(w + ": warning: edges[0] (a -> b): lamps[1]: lamp \"B\"", 0), 0u) << r.err;
  const ToolRun quiet = run({ "-q", w });
  EXPECT_EQ(quiet.status, 0);
  EXPECT_EQ(quiet.err, "");
}

TEST(CheckMap, VerbosePrintsDerivedTags)
{
  const ToolRun r = run({ "-v", kL });
  EXPECT_EQ(r.status, 0);
  const auto l = lines(r.out);
  ASSERT_EQ(l.size(), 3u) << r.out;
  EXPECT_EQ(l[1], "  start -> corner: 12.00 m, 5 lamps, mean spacing 2.40 m, doors left -, right -, lamps "
                  "L01,L02,L03,L04,L05");
}

TEST(CheckMap, UsageErrors)
{
  const ToolRun none = run({});
  EXPECT_EQ(none.status, 2);
  EXPECT_EQ(none.out, "");
  EXPECT_NE(none.err.find("usage: check_map"), std::string::npos);
  const ToolRun bad_opt = run({ "--frobnicate", kL });
  EXPECT_EQ(bad_opt.status, 2);
  EXPECT_NE(bad_opt.err.find("unknown option \"--frobnicate\""), std::string::npos);
  const ToolRun help = run({ "--help" });
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("usage: check_map"), std::string::npos);
  // "--" ends the options: a file named like an option.
  const ToolRun dash = run({ "--", "-v" });
  EXPECT_EQ(dash.status, 1);
  EXPECT_EQ(dash.err, "-v: cannot open: No such file or directory\n");
}

// The installed tool itself: built next to this test (devel/lib/ceiling_lamp_nav).
TEST(CheckMap, BinaryThroughTheShell)
{
  const std::string bin = kTool;
  TempFiles t;
  const std::string errf = t.write("stderr.txt", "");
  const std::string outf = t.write("stdout.txt", "");
  auto sh = [&](const std::string& args) {
    const int rc = std::system((bin + " " + args + " >" + outf + " 2>" + errf).c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  EXPECT_EQ(sh(kL), 0);
  EXPECT_EQ(slurp(outf), kL + ": 9 lamps, 3 nodes, 2 edges\n");
  const std::string empty = t.write("empty.yaml", "");
  EXPECT_EQ(sh(empty), 1);
  EXPECT_EQ(slurp(errf), empty + ": file is empty\n");
  EXPECT_EQ(sh(""), 2);
  EXPECT_NE(slurp(errf).find("usage: check_map"), std::string::npos);
}

TEST(CheckMap, Obstacles)
{
  const std::string ok = std::string(CLN_TEST_DATA_DIR) + "/maps/obstacle_corridor.yaml";
  const ToolRun good = run({ ok });
  EXPECT_EQ(good.status, 0) << good.err;
  EXPECT_EQ(good.out, ok + ": 5 lamps, 4 nodes, 3 edges\n");
  TempFiles t;
  const std::string bad = t.write("obstacles.yaml", "ceiling_height: 2.9\nlamps: []\nnodes:\n"
                                                    "  - {id: a, type: corridor, x: 0, y: 0}\nedges: []\nobstacles:\n"
                                                    "  - {id: box, polygon: [[0, 0], [1, 0]]}\n"
                                                    "  - {id: box, polygon: [[0, 0], [1, 1], [1, 0], [0, 1]]}\n"
                                                    "  - {id: c, polygon: [[0, 0], [x, 0], [1, 1]]}\n");
  const ToolRun r = run({ bad });
  EXPECT_EQ(r.status, 1);
  const std::vector<std::string> expected = {
    bad + ": obstacles[0] (box): polygon: expected a list of at least 3 points [x, y], got a list [[0, 0], [1, 0]] (line 7)",
    bad + ": obstacles[1] (box): id: duplicate id \"box\", already used by obstacles[0] (box) (line 8)",
    bad + ": obstacles[1] (box): polygon: self-intersecting: side 0-1 meets side 2-3 (line 8)",
    bad + ": obstacles[2] (c): polygon[1]: expected a point [x, y] of finite numbers, got a list [x, 0] (line 9)",
  };
  EXPECT_EQ(lines(r.err), expected) << r.err;
}

// The invalid maps shipped in test/data/maps (also used by ROS-level tests).
TEST(CheckMap, ShippedInvalidMaps)
{
  const std::string dir = std::string(CLN_TEST_DATA_DIR) + "/maps/";
  const ToolRun r = run({ dir + "empty.yaml", dir + "not_yaml.yaml", dir + "many_errors.yaml" });
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.out, "");
  const std::string f = dir + "many_errors.yaml";
  const std::vector<std::string> expected = {
    dir + "empty.yaml: file is empty",
    dir + "not_yaml.yaml: not valid YAML: end of sequence flow not found at line 3, column 1",
    f + ": lamp_size: width: must be positive, got \"0\" (line 3)",
    f + ": lamps[1] (L01): id: duplicate id \"L01\", already used by lamps[0] (L01) (line 6)",
    f + ": lamps[2] (L03): x: expected a number, got \"six\" (line 7)",
    f + ": lamps[3] (L04): y: not a finite number: \".nan\" (line 8)",
    f + ": lamps[4] (L05): yaw: missing required key (line 9)",
    f + ": ceiling_height: missing required key (lamps[0] (L01) has no z)",
    f + ": nodes[1] (hall): type: unknown node type \"lobby\" (expected one of corridor, t_junction, corner, "
        "end_corridor, door, room) (line 12)",
    f + ": edges[0] (home -> corner): to: unknown node \"corner\" (line 14)",
    f + ": edges[0] (home -> corner): lamps[1]: unknown lamp \"L99\" (line 14)",
  };
  EXPECT_EQ(lines(r.err), expected) << r.err;
}

namespace
{
//! The stderr of refused files: one line per file, naming it, short and free of raw control bytes.
void expectOneShortLineEach(const ToolRun& r, const std::vector<std::string>& files)
{
  EXPECT_EQ(r.status, 1);
  const std::vector<std::string> l = lines(r.err);
  ASSERT_EQ(l.size(), files.size()) << r.err.substr(0, 400);
  for (std::size_t i = 0; i < l.size(); ++i)
  {
    EXPECT_LT(l[i].size(), 200u) << l[i].substr(0, 400);
    EXPECT_EQ(l[i].rfind(files[i] + ": ", 0), 0u) << l[i].substr(0, 400);
    EXPECT_TRUE(std::all_of(l[i].begin(), l[i].end(), [](char c) { return static_cast<unsigned char>(c) >= 0x20; }))
        << "raw control byte in: " << l[i].substr(0, 400);
  }
}
}  // namespace

// A binary or wrongly encoded file is refused in one short line that says why, never quoting it.
TEST(CheckMap, BinaryAndNonUtf8FilesGiveOneShortLine)
{
  TempFiles t;
  std::mt19937 rng(7);
  std::string bytes(16384, '\0');
  for (char& c : bytes)
    c = static_cast<char>(1 + rng() % 255);  // no NUL yet
  const std::string no_nul = t.write("random.yaml", bytes);
  bytes[1234] = '\0';
  bytes[5000] = '\0';
  const std::string binary = t.write("binary.yaml", bytes);
  const std::string latin1 = t.write("latin1.yaml", "ceiling_height: 2.9\nlamps:\n  - {id: L\xe9mpe, x: 1, y: 0, yaw: 0}\n"
                                                    "# Flur gr\xfcn\nnodes: []\nedges: []\n");

  const ToolRun b = run({ binary });
  expectOneShortLineEach(b, { binary });
  EXPECT_EQ(b.err, binary + ": not valid YAML text: the file is binary (NUL byte at offset 1234)\n");
  const ToolRun n = run({ no_nul });
  expectOneShortLineEach(n, { no_nul });
  EXPECT_EQ(n.err.rfind(no_nul + ": not valid YAML text: the file is binary (", 0), 0u) << n.err.substr(0, 400);
  const ToolRun l = run({ latin1 });
  expectOneShortLineEach(l, { latin1 });
  EXPECT_EQ(l.err.rfind(latin1 + ": not valid YAML text: invalid UTF-8 byte 0xe9 at line 3, column 11", 0), 0u) << l.err;

  // All at once: one line each, in order.
  const ToolRun all = run({ binary, latin1, no_nul, kL });
  expectOneShortLineEach(all, { binary, latin1, no_nul });
  EXPECT_EQ(all.out, kL + ": 9 lamps, 3 nodes, 2 edges\n");
}

// Huge single-line files: a plain scalar is valid YAML but no map (the value is quoted, cut);
// an unclosed flow sequence is not valid YAML (parser line and column, nothing quoted).
TEST(CheckMap, HugeSingleLineFilesGiveOneShortLine)
{
  TempFiles t;
  const std::string scalar = t.write("scalar.yaml", std::string(20000, 'x') + "\n");
  const std::string unclosed = t.write("unclosed.yaml", "[" + std::string(20000, 'x') + "\n");
  const ToolRun s = run({ scalar });
  expectOneShortLineEach(s, { scalar });
  EXPECT_EQ(s.err, scalar + ": top level: expected a mapping with lamps, nodes and edges, got \"" + std::string(57, 'x') +
                       "...\" (line 1)\n");
  const ToolRun u = run({ unclosed });
  expectOneShortLineEach(u, { unclosed });
  EXPECT_EQ(u.err, unclosed + ": not valid YAML: end of sequence flow not found at line 2, column 1\n");
}
