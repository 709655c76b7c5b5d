// Map loading and validation: the contract's table of keys and defaults, every error kind in the
// check_map format, all problems in one pass, warnings, derived tags, the shipped maps.

#include "ceiling_lamp_nav/map/topological_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

const char* const kValid = R"(
frame_id: map
ceiling_height: 2.90
lamp_size: {length: 1.20, width: 0.30}
lamps:
  - {id: L01, x: 1.2, y: 0.0, yaw: 1.5708}
  - {id: L02, x: 3.6, y: 0.0, yaw: 1.5708, length: 1.50, width: 0.20}
nodes:
  - {id: home, type: end_corridor, x: 0.0, y: 0.0, yaw: 0.0}
  - {id: corner, type: corner, x: 21.6, y: 0.0}
  - {id: lab_door, type: door, x: 21.6, y: 11.0, yaw: 1.5708}
edges:
  - {from: home, to: corner, lamps: [L01, L02]}
  - {from: corner, to: lab_door}
)";

bool contains(const std::vector<std::string>& v, const std::string& s)
{
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string joined(const std::vector<std::string>& v)
{
  std::string s;
  for (const auto& x : v)
    s += x + "\n";
  return s;
}

//! A valid map with one line replaced, for single-error cases.
std::string withLamp(const std::string& lamp_line)
{
  return "ceiling_height: 2.9\nlamp_size: {length: 1.2, width: 0.3}\nlamps:\n  - {id: L01, x: 0, y: 0, yaw: 0}\n  - " +
         lamp_line + "\nnodes:\n  - {id: a, type: corridor, x: 0, y: 0}\nedges: []\n";
}

}  // namespace

TEST(MapLoader, ContractExampleLoads)
{
  const MapLoadResult r = loadMapFromString(kValid, "ex.yaml");
  ASSERT_TRUE(r.ok()) << joined(r.errors);
  const TopologicalMap& m = *r.map;
  EXPECT_EQ(m.frame_id, "map");
  EXPECT_DOUBLE_EQ(m.ceiling_height, 2.9);
  ASSERT_EQ(m.lamps.size(), 2u);
  ASSERT_EQ(m.nodes.size(), 3u);
  ASSERT_EQ(m.edges.size(), 2u);
  // Defaults: z from ceiling_height, size from lamp_size; own size overrides.
  EXPECT_DOUBLE_EQ(m.lamps[0].z, 2.9);
  EXPECT_DOUBLE_EQ(m.lamps[0].length, 1.2);
  EXPECT_DOUBLE_EQ(m.lamps[0].width, 0.3);
  EXPECT_DOUBLE_EQ(m.lamps[1].length, 1.5);
  EXPECT_DOUBLE_EQ(m.lamps[1].width, 0.2);
  EXPECT_DOUBLE_EQ(m.lamps[1].yaw, 1.5708);
  EXPECT_EQ(m.nodes[0].type, NodeType::EndCorridor);
  ASSERT_TRUE(m.nodes[0].yaw.has_value());
  EXPECT_FALSE(m.nodes[1].yaw.has_value());
  EXPECT_EQ(m.nodes[2].type, NodeType::Door);
  EXPECT_EQ(m.edges[1].lamps.size(), 0u);
  EXPECT_EQ(m.source, "ex.yaml");
  // Lookups
  EXPECT_EQ(m.lampIndex("L02"), 1);
  EXPECT_EQ(m.lampIndex("nope"), -1);
  EXPECT_EQ(m.nodeIndex("lab_door"), 2);
  ASSERT_NE(m.node("corner"), nullptr);
  EXPECT_DOUBLE_EQ(m.node("corner")->x, 21.6);
  EXPECT_EQ(m.lamp("L03"), nullptr);
}

TEST(MapLoader, DerivedTags)
{
  const MapLoadResult r = loadMapFromString(kValid, "ex.yaml");
  ASSERT_TRUE(r.ok());
  const MapEdge& e = r.map->edges[0];
  EXPECT_NEAR(e.length, 21.6, 1e-12);
  EXPECT_EQ(e.lampCount(), 2u);
  ASSERT_EQ(e.lamp_progress.size(), 2u);
  EXPECT_NEAR(e.lamp_progress[0], 1.2, 1e-12);
  EXPECT_NEAR(e.lamp_progress[1], 3.6, 1e-12);
  EXPECT_NEAR(e.lamp_lateral[0], 0.0, 1e-12);
  EXPECT_NEAR(e.mean_lamp_spacing, 2.4, 1e-12);
  EXPECT_NEAR(r.map->edges[1].length, 11.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.map->edges[1].mean_lamp_spacing, 0.0);
}

TEST(MapLoader, DefaultsFrameAndNoCeilingHeightWhenEveryLampHasZAndSize)
{
  const char* text = R"(
lamps:
  - {id: A, x: 0, y: 0, yaw: 0, z: 3.1, length: 0.6, width: 0.6}
nodes: []
edges: []
)";
  const MapLoadResult r = loadMapFromString(text, "m.yaml");
  ASSERT_TRUE(r.ok()) << joined(r.errors);
  EXPECT_EQ(r.map->frame_id, "map");
  EXPECT_DOUBLE_EQ(r.map->lamps[0].z, 3.1);
  EXPECT_FALSE(r.map->lamp_length.has_value());
}

TEST(MapLoader, NullListsAreEmpty)
{
  const MapLoadResult r = loadMapFromString("lamps:\nnodes:\nedges:\n", "m.yaml");
  ASSERT_TRUE(r.ok()) << joined(r.errors);
  EXPECT_TRUE(r.map->lamps.empty());
}

TEST(MapLoader, UnknownKeysAreKeptAndIgnored)
{
  const char* text = R"(
ceiling_height: 2.9
lamp_size: {length: 1.2, width: 0.3}
building: {name: "Faculty", floor: 1}
lamps:
  - {id: A, x: 0, y: 0, yaw: 0, brand: Philips}
nodes:
  - {id: n, type: room, x: 0, y: 0, description: "robotics lab"}
edges:
  - {from: n, to: n, lamps: [A], note: loop}
)";
  const MapLoadResult r = loadMapFromString(text, "m.yaml");
  ASSERT_TRUE(r.ok()) << joined(r.errors);
  const TopologicalMap& m = *r.map;
  ASSERT_EQ(m.unknown_keys.size(), 1u);
  EXPECT_EQ(m.unknown_keys[0].first, "building");
  EXPECT_NE(m.unknown_keys[0].second.find("Faculty"), std::string::npos);
  ASSERT_EQ(m.lamps[0].unknown_keys.size(), 1u);
  EXPECT_EQ(m.lamps[0].unknown_keys[0].first, "brand");
  EXPECT_EQ(m.lamps[0].unknown_keys[0].second, "Philips");
  ASSERT_EQ(m.nodes[0].unknown_keys.size(), 1u);
  EXPECT_EQ(m.nodes[0].unknown_keys[0].second, "robotics lab");
  ASSERT_EQ(m.edges[0].unknown_keys.size(), 1u);
  EXPECT_EQ(m.edges[0].unknown_keys[0].first, "note");
  // The self-loop is legal but suspicious.
  EXPECT_TRUE(contains(r.warnings, "m.yaml: edges[0] (n -> n): to: edge from a node to itself")) << joined(r.warnings);
}

TEST(MapLoader, MisspeltKeyIsAWarningNotAnError)
{
  const MapLoadResult r = loadMapFromString(withLamp("{id: L02, x: 1, y: 0, yaw: 0, lenght: 2}"), "m.yaml");
  ASSERT_TRUE(r.ok()) << joined(r.errors);
  EXPECT_TRUE(contains(r.warnings, "m.yaml: lamps[1] (L02): lenght: unknown key, ignored (did you mean \"length\"?) (line 5)"))
      << joined(r.warnings);
  EXPECT_DOUBLE_EQ(r.map->lamps[1].length, 1.2);
}

TEST(MapLoader, NodeTypesAllParse)
{
  for (NodeType t : { NodeType::Corridor, NodeType::TJunction, NodeType::Corner, NodeType::EndCorridor,
                      NodeType::Door, NodeType::Room })
  {
    ASSERT_TRUE(parseNodeType(toString(t)).has_value());
    EXPECT_EQ(*parseNodeType(toString(t)), t);
  }
  EXPECT_FALSE(parseNodeType("hall").has_value());
  EXPECT_FALSE(parseNodeType("Corridor").has_value());
}

// ---- each error kind, exact format ---------------------------------------------------------------

struct ErrorCase
{
  std::string lamp_line;
  std::string expected;
};

TEST(MapLoader, EachLampErrorKindExactFormat)
{
  const std::vector<ErrorCase> cases = {
    { "{id: L02, y: 0, yaw: 0}", "m.yaml: lamps[1] (L02): x: missing required key (line 5)" },
    { "{id: L02, x: abc, y: 0, yaw: 0}", "m.yaml: lamps[1] (L02): x: expected a number, got \"abc\" (line 5)" },
    { "{id: L02, x: \"1.5\", y: 0, yaw: 0}",
      "m.yaml: lamps[1] (L02): x: expected a number, got the quoted string \"1.5\" (line 5)" },
    { "{id: L02, x: [1, 2], y: 0, yaw: 0}", "m.yaml: lamps[1] (L02): x: expected a number, got a list [1, 2] (line 5)" },
    { "{id: L02, x: 1, y: 0, yaw: }", "m.yaml: lamps[1] (L02): yaw: expected a number, got no value (null) (line 5)" },
    { "{id: L02, x: .nan, y: 0, yaw: 0}", "m.yaml: lamps[1] (L02): x: not a finite number: \".nan\" (line 5)" },
    { "{id: L02, x: 1, y: -.inf, yaw: 0}", "m.yaml: lamps[1] (L02): y: not a finite number: \"-.inf\" (line 5)" },
    { "{id: L02, x: 1, y: 0, yaw: 1e999}", "m.yaml: lamps[1] (L02): yaw: not a finite number: \"1e999\" (line 5)" },
    { "{id: L02, x: 1, y: 0, yaw: 0, length: 0}", "m.yaml: lamps[1] (L02): length: must be positive, got \"0\" (line 5)" },
    { "{id: L02, x: 1, y: 0, yaw: 0, width: -0.3}",
      "m.yaml: lamps[1] (L02): width: must be positive, got \"-0.3\" (line 5)" },
    { "{id: L01, x: 1, y: 0, yaw: 0}",
      "m.yaml: lamps[1] (L01): id: duplicate id \"L01\", already used by lamps[0] (L01) (line 5)" },
    { "{x: 1, y: 0, yaw: 0}", "m.yaml: lamps[1]: id: missing required key (line 5)" },
    { "{id: [a], x: 1, y: 0, yaw: 0}", "m.yaml: lamps[1]: id: expected a string, got a list [a] (line 5)" },
    { "{id: \"\", x: 1, y: 0, yaw: 0}", "m.yaml: lamps[1]: id: must not be empty (line 5)" },
    { "just_a_string", "m.yaml: lamps[1]: expected a mapping {id, x, y, yaw}, got \"just_a_string\" (line 5)" },
    { "{id: L02, x: 1, x: 2, y: 0, yaw: 0}", "m.yaml: lamps[1] (L02): x: duplicate key (only the first is used) (line 5)" },
  };
  for (const auto& c : cases)
  {
    const MapLoadResult r = loadMapFromString(withLamp(c.lamp_line), "m.yaml");
    EXPECT_FALSE(r.ok()) << c.lamp_line;
    EXPECT_FALSE(r.map.has_value()) << c.lamp_line;
    ASSERT_EQ(r.errors.size(), 1u) << c.lamp_line << "\n" << joined(r.errors);
    EXPECT_EQ(r.errors[0], c.expected) << c.lamp_line;
  }
}

TEST(MapLoader, NodeAndEdgeErrorsExactFormat)
{
  const char* text = R"(ceiling_height: 2.9
lamp_size: {length: 1.2, width: 0.3}
lamps:
  - {id: L01, x: 0, y: 0, yaw: 0}
nodes:
  - {id: a, type: hall, x: 0, y: 0}
  - {id: b, x: 1, y: 0}
  - {id: a, type: corner, x: 2, y: 0}
  - {id: c, type: door, x: 3, y: 0, yaw: .inf}
edges:
  - {from: a, to: zz, lamps: [L01, L99]}
  - {from: a}
  - {from: a, to: b, lamps: L01}
  - [a, b]
)";
  const MapLoadResult r = loadMapFromString(text, "m.yaml");
  EXPECT_FALSE(r.ok());
  const std::vector<std::string> expected = {
    "m.yaml: nodes[0] (a): type: unknown node type \"hall\" (expected one of corridor, t_junction, corner, "
    "end_corridor, door, room) (line 6)",
    "m.yaml: nodes[1] (b): type: missing required key (line 7)",
    "m.yaml: nodes[2] (a): id: duplicate id \"a\", already used by nodes[0] (a) (line 8)",
    "m.yaml: nodes[3] (c): yaw: not a finite number: \".inf\" (line 9)",
    "m.yaml: edges[0] (a -> zz): to: unknown node \"zz\" (line 11)",
    "m.yaml: edges[0] (a -> zz): lamps[1]: unknown lamp \"L99\" (line 11)",
    "m.yaml: edges[1]: to: missing required key (line 12)",
    "m.yaml: edges[2] (a -> b): lamps: expected a list of lamp ids, got \"L01\" (line 13)",
    "m.yaml: edges[3]: expected a mapping {from, to, lamps}, got a list [a, b] (line 14)",
  };
  EXPECT_EQ(r.errors, expected) << joined(r.errors);
}

TEST(MapLoader, TopLevelErrors)
{
  {
    const MapLoadResult r = loadMapFromString("nodes: []\nedges: []\n", "m.yaml");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0], "m.yaml: lamps: missing required key");
  }
  {
    const MapLoadResult r = loadMapFromString("lamps: {a: 1}\nnodes: 3\nedges: []\n", "m.yaml");
    const std::vector<std::string> expected = { "m.yaml: lamps: expected a list, got a mapping {a: 1} (line 1)",
                                                "m.yaml: nodes: expected a list, got \"3\" (line 2)" };
    EXPECT_EQ(r.errors, expected);
  }
  {
    // ceiling_height and lamp_size are needed because a lamp relies on them
    const MapLoadResult r = loadMapFromString("lamps:\n  - {id: A, x: 0, y: 0, yaw: 0}\nnodes: []\nedges: []\n", "m.yaml");
    const std::vector<std::string> expected = { "m.yaml: ceiling_height: missing required key (lamps[0] (A) has no z)",
                                                "m.yaml: lamp_size: missing required key (lamps[0] (A) has no length)" };
    EXPECT_EQ(r.errors, expected);
  }
  {
    const MapLoadResult r = loadMapFromString(
        "ceiling_height: -1\nlamp_size: {length: 1.2}\nframe_id: [x]\nlamps: []\nnodes: []\nedges: []\n", "m.yaml");
    const std::vector<std::string> expected = { "m.yaml: frame_id: expected a string, got a list [x] (line 3)",
                                                "m.yaml: ceiling_height: must be positive, got \"-1\" (line 1)",
                                                "m.yaml: lamp_size: width: missing required key (line 2)" };
    EXPECT_EQ(r.errors, expected);
  }
  {
    const MapLoadResult r = loadMapFromString("lamp_size: 1.2\nlamps: []\nnodes: []\nedges: []\n", "m.yaml");
    ASSERT_EQ(r.errors.size(), 1u);
    EXPECT_EQ(r.errors[0], "m.yaml: lamp_size: expected a mapping {length: L, width: W}, got \"1.2\" (line 1)");
  }
}

TEST(MapLoader, TopLevelNotAMapping)
{
  const MapLoadResult r = loadMapFromString("- 1\n- 2\n", "m.yaml");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0], "m.yaml: top level: expected a mapping with lamps, nodes and edges, got a list [1, 2] (line 1)");
  const MapLoadResult s = loadMapFromString("hello\n", "m.yaml");
  ASSERT_EQ(s.errors.size(), 1u);
  EXPECT_EQ(s.errors[0], "m.yaml: top level: expected a mapping with lamps, nodes and edges, got \"hello\" (line 1)");
}

TEST(MapLoader, EmptyFile)
{
  for (const char* text : { "", "\n\n", "# only a comment\n", "---\n" })
  {
    const MapLoadResult r = loadMapFromString(text, "e.yaml");
    ASSERT_EQ(r.errors.size(), 1u) << "[" << text << "]";
    EXPECT_EQ(r.errors[0], "e.yaml: file is empty");
  }
}

TEST(MapLoader, NotYaml)
{
  const MapLoadResult r = loadMapFromString("lamps: [1,\n", "bad.yaml");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0], "bad.yaml: not valid YAML: end of sequence flow not found at line 2, column 1");
  const MapLoadResult s = loadMapFromString("a: b: c\n", "bad.yaml");
  ASSERT_EQ(s.errors.size(), 1u);
  EXPECT_EQ(s.errors[0].rfind("bad.yaml: not valid YAML: ", 0), 0u) << s.errors[0];
  EXPECT_NE(s.errors[0].find(" at line 1, column "), std::string::npos) << s.errors[0];
}

TEST(MapLoader, SeveralDocuments)
{
  const MapLoadResult r = loadMapFromString("lamps: []\n---\nnodes: []\n", "m.yaml");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0], "m.yaml: holds 2 YAML documents; the file must be a single document");
}

TEST(MapLoader, AllProblemsInOnePass)
{
  const char* text = R"(lamp_size: {length: 0, width: 0.3}
lamps:
  - {id: L01, x: 0, y: 0}
  - {id: L01, x: 1, y: zero, yaw: 0}
nodes:
  - {id: a, type: bogus, x: 0, y: 0}
edges:
  - {from: a, to: b, lamps: [L01, L07]}
)";
  const MapLoadResult r = loadMapFromString(text, "many.yaml");
  const std::vector<std::string> expected = {
    "many.yaml: lamp_size: length: must be positive, got \"0\" (line 1)",
    "many.yaml: lamps[0] (L01): yaw: missing required key (line 3)",
    "many.yaml: lamps[1] (L01): id: duplicate id \"L01\", already used by lamps[0] (L01) (line 4)",
    "many.yaml: lamps[1] (L01): y: expected a number, got \"zero\" (line 4)",
    "many.yaml: ceiling_height: missing required key (lamps[0] (L01) has no z)",
    "many.yaml: nodes[0] (a): type: unknown node type \"bogus\" (expected one of corridor, t_junction, corner, "
    "end_corridor, door, room) (line 6)",
    "many.yaml: edges[0] (a -> b): to: unknown node \"b\" (line 8)",
    "many.yaml: edges[0] (a -> b): lamps[1]: unknown lamp \"L07\" (line 8)",
  };
  EXPECT_EQ(r.errors, expected) << joined(r.errors);
  EXPECT_FALSE(r.map.has_value());
}

TEST(MapLoader, CannotOpen)
{
  const MapLoadResult r = loadMap("/nonexistent/dir/map.yaml");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0], "/nonexistent/dir/map.yaml: cannot open: No such file or directory");
  const MapLoadResult d = loadMap("/tmp");
  ASSERT_EQ(d.errors.size(), 1u);
  EXPECT_EQ(d.errors[0], "/tmp: cannot open: Is a directory");
}

TEST(MapLoader, LoadsFromFileWithPathInMessages)
{
  char name[] = "/tmp/test_map_loader_XXXXXX";
  const int fd = mkstemp(name);
  ASSERT_GE(fd, 0);
  {
    std::ofstream out(name);
    out << "lamps: []\nnodes: [{id: a, type: corner, x: 0}]\nedges: []\n";
  }
  const MapLoadResult r = loadMap(name);
  std::remove(name);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0], std::string(name) + ": nodes[0] (a): y: missing required key (line 2)");
}

// ---- warnings ------------------------------------------------------------------------------------

TEST(MapLoader, WarningsForOrderDistanceAndIsolatedNodes)
{
  const char* text = R"(ceiling_height: 2.9
lamp_size: {length: 1.2, width: 0.3}
lamps:
  - {id: A, x: 1, y: 0, yaw: 0}
  - {id: B, x: 3, y: 0, yaw: 0}
  - {id: C, x: 5, y: 3, yaw: 0}
nodes:
  - {id: p, type: corridor, x: 0, y: 0}
  - {id: q, type: corridor, x: 10, y: 0}
  - {id: lonely, type: room, x: 50, y: 50}
edges:
  - {from: p, to: q, lamps: [B, A, C, C]}
  - {from: q, to: p}
)";
  const MapLoadResult r = loadMapFromString(text, "w.yaml");
  ASSERT_TRUE(r.ok()) << joined(r.errors);
  const std::vector<std::string> expected = {
    "w.yaml: edges[0] (p -> q): lamps[1]: lamp \"A\" (at 1.00 m from p) is listed after \"B\" (at 3.00 m): lamps "
    "must be listed in the order met going from p to q",
    "w.yaml: edges[0] (p -> q): lamps[2]: lamp \"C\" is 3.00 m from the edge (more than 2.00 m)",
    "w.yaml: edges[0] (p -> q): lamps[3]: lamp \"C\" is listed more than once on this edge",
    "w.yaml: edges[0] (p -> q): lamps[3]: lamp \"C\" is 3.00 m from the edge (more than 2.00 m)",
    "w.yaml: edges[1] (q -> p): joins the same nodes as edges[0]",
    "w.yaml: nodes[2] (lonely): no edge reaches this node",
  };
  EXPECT_EQ(r.warnings, expected) << joined(r.warnings);
  EXPECT_NEAR(r.map->edges[0].lamp_lateral[2], 3.0, 1e-12);
}

TEST(MapLoader, DoorsLeftAndRight)
{
  const char* text = R"(ceiling_height: 2.9
lamp_size: {length: 1.2, width: 0.3}
lamps: []
nodes:
  - {id: a, type: end_corridor, x: 0, y: 0, yaw: 0}
  - {id: b, type: corridor, x: 10, y: 0}
  - {id: d_left, type: door, x: 4, y: 1.2, yaw: 1.57}
  - {id: d_right1, type: door, x: 7, y: -1.2}
  - {id: d_right0, type: door, x: 2, y: -1.0}
  - {id: far, type: door, x: 5, y: 8}
  - {id: room, type: room, x: 5, y: -1}
edges:
  - {from: a, to: b}
  - {from: a, to: d_left}
  - {from: b, to: d_right1}
  - {from: a, to: d_right0}
  - {from: a, to: far}
  - {from: b, to: room}
)";
  const MapLoadResult r = loadMapFromString(text, "d.yaml");
  ASSERT_TRUE(r.ok()) << joined(r.errors);
  const MapEdge& e = r.map->edges[0];
  EXPECT_EQ(e.doors_left, std::vector<std::string>({ "d_left" }));
  EXPECT_EQ(e.doors_right, std::vector<std::string>({ "d_right0", "d_right1" }));
}

TEST(MapLoader, RequireYaw)
{
  const MapLoadResult r = loadMapFromString(kValid, "ex.yaml");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(requireYaw(*r.map, "home", "start_node"), "");
  EXPECT_EQ(requireYaw(*r.map, "corner", "start_node"),
            "ex.yaml: nodes[1] (corner): yaw: missing, but start_node needs a node with a yaw");
  EXPECT_EQ(requireYaw(*r.map, "kitchen", "goal"),
            "ex.yaml: goal: unknown node \"kitchen\" (nodes: home, corner, lab_door)");
}

TEST(MapLoader, ComputeDerivedOnMapBuiltInCode)
{
  TopologicalMap m;
  m.source = "code";
  m.lamps.push_back({ "A", 1.0, 1.0, 2.9, 0.0, 1.2, 0.3, {} });
  MapNode a;
  a.id = "a";
  MapNode b;
  b.id = "b";
  b.x = 0.0;
  b.y = 4.0;
  m.nodes = { a, b };
  MapEdge e;
  e.from = "a";
  e.to = "b";
  e.lamps = { "A" };
  m.edges = { e };
  const auto w = computeDerived(m);
  EXPECT_TRUE(w.empty()) << joined(w);
  EXPECT_DOUBLE_EQ(m.edges[0].length, 4.0);
  EXPECT_DOUBLE_EQ(m.edges[0].lamp_progress[0], 1.0);
  EXPECT_DOUBLE_EQ(m.edges[0].lamp_lateral[0], -1.0);  // x = +1 is to the right when going +y
  // A stale index never gives a wrong answer.
  m.lamps.insert(m.lamps.begin(), MapLamp{ "Z", 0, 0, 0, 0, 1, 1, {} });
  EXPECT_EQ(m.lampIndex("A"), 1);
  EXPECT_EQ(m.lampIndex("Z"), 0);
}

// ---- the shipped maps -------------------------------------------------------------------------

TEST(ShippedMaps, FacultyLoadsWithPaperLayout)
{
  const std::string path = std::string(CLN_SOURCE_DIR) + "/maps/faculty.yaml";
  const MapLoadResult r = loadMap(path);
  ASSERT_TRUE(r.ok()) << joined(r.errors);
  EXPECT_TRUE(r.warnings.empty()) << joined(r.warnings);
  const TopologicalMap& m = *r.map;
  EXPECT_DOUBLE_EQ(m.ceiling_height, 2.9);
  const MapNode* home = m.node("home");
  ASSERT_NE(home, nullptr);
  EXPECT_EQ(home->type, NodeType::EndCorridor);
  EXPECT_EQ(requireYaw(m, "home", "start_node"), "");
  EXPECT_EQ(requireYaw(m, "lab_door", "goal"), "");
  const MapNode* door = m.node("lab_door");
  ASSERT_NE(door, nullptr);
  EXPECT_EQ(door->type, NodeType::Door);
  // The first corridor: 5 lamps every 2.4 m, lamps across the corridor, the lab door on the right
  // right after the 5th lamp.
  const MapEdge& e = m.edges[0];
  EXPECT_EQ(e.from, "home");
  ASSERT_EQ(e.lamps.size(), 5u);
  EXPECT_NEAR(e.mean_lamp_spacing, 2.4, 1e-9);
  EXPECT_EQ(e.doors_right, std::vector<std::string>({ "lab_door" }));
  const MapLamp* l5 = m.lamp(e.lamps[4]);
  ASSERT_NE(l5, nullptr);
  EXPECT_LT(l5->x, door->x);
  EXPECT_NEAR(door->x - l5->x, 1.2, 1e-9);
  for (const auto& id : e.lamps)
    EXPECT_NEAR(std::cos(m.lamp(id)->yaw), 0.0, 1e-6) << id << " not across the corridor";
  for (const MapLamp& l : m.lamps)
    EXPECT_NEAR(l.z, 2.9, 1e-12);
  // Node types of the paper's vocabulary are all present.
  for (NodeType t : { NodeType::Corridor, NodeType::TJunction, NodeType::Corner, NodeType::EndCorridor,
                      NodeType::Door, NodeType::Room })
    EXPECT_TRUE(std::any_of(m.nodes.begin(), m.nodes.end(), [t](const MapNode& n) { return n.type == t; }))
        << toString(t);
}

TEST(ShippedMaps, LCorridorLoads)
{
  const MapLoadResult r = loadMap(std::string(CLN_SOURCE_DIR) + "/maps/l_corridor.yaml");
  ASSERT_TRUE(r.ok()) << joined(r.errors);
  EXPECT_TRUE(r.warnings.empty()) << joined(r.warnings);
  const TopologicalMap& m = *r.map;
  ASSERT_EQ(m.edges.size(), 2u);
  EXPECT_NEAR(m.edges[0].length, 12.0, 1e-9);
  EXPECT_NEAR(m.edges[1].length, 9.6, 1e-9);
  EXPECT_NEAR(m.edges[0].mean_lamp_spacing, 2.4, 1e-9);
  EXPECT_NEAR(m.edges[1].mean_lamp_spacing, 2.4, 1e-9);
  // The lamp over the corner belongs to both legs.
  EXPECT_EQ(m.edges[0].lamps.back(), m.edges[1].lamps.front());
  EXPECT_EQ(m.edges[0].from, "start");
  EXPECT_EQ(requireYaw(m, "start", "start_node"), "");
  EXPECT_EQ(requireYaw(m, "end", "goal"), "");
  EXPECT_EQ(m.node("end")->type, NodeType::Door);
  // Lamps across each leg: leg 1 runs along x (lamp yaw pi/2), leg 2 along y (lamp yaw 0).
  for (std::size_t k = 0; k + 1 < m.edges[0].lamps.size(); ++k)
    EXPECT_NEAR(std::cos(m.lamp(m.edges[0].lamps[k])->yaw), 0.0, 1e-6);
  for (std::size_t k = 1; k < m.edges[1].lamps.size(); ++k)
    EXPECT_NEAR(std::sin(m.lamp(m.edges[1].lamps[k])->yaw), 0.0, 1e-6);
}

// Damaged files (truncated, bytes changed) never crash or throw: either a valid map or errors.
TEST(MapLoader, DamagedFilesNeverCrash)
{
  std::ifstream in(std::string(CLN_SOURCE_DIR) + "/maps/faculty.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  ASSERT_GT(text.size(), 1000u);
  std::mt19937 rng(7);
  const std::string alphabet = "{}[]:,-#&*!|>'\"%@` \n\t0123456789.eE+abcxyz";
  int valid = 0, invalid = 0;
  for (int i = 0; i < 400; ++i)
  {
    std::string t = text;
    if (i % 4 == 0)
      t.resize(std::uniform_int_distribution<std::size_t>(0, t.size())(rng));
    else
      for (int k = 0; k < 1 + i % 5; ++k)
        t[std::uniform_int_distribution<std::size_t>(0, t.size() - 1)(rng)] =
            alphabet[std::uniform_int_distribution<std::size_t>(0, alphabet.size() - 1)(rng)];
    MapLoadResult r;
    ASSERT_NO_THROW(r = loadMapFromString(t, "damaged.yaml")) << t;
    if (r.ok())
      ++valid;
    else
    {
      ++invalid;
      ASSERT_FALSE(r.errors.empty());
      for (const auto& e : r.errors)
        ASSERT_EQ(e.rfind("damaged.yaml: ", 0), 0u) << e;
    }
  }
  EXPECT_GT(invalid, 0);
  EXPECT_GT(valid + invalid, 399);
}

// ---- obstacles -------------------------------------------------------------------------------------

namespace
{

std::string withObstacles(const std::string& obstacles)
{
  return "ceiling_height: 2.9\nlamp_size: {length: 1.2, width: 0.3}\nlamps: []\nnodes:\n"
         "  - {id: a, type: corridor, x: 0, y: 0}\nedges: []\nobstacles:\n" +
         obstacles;
}

}  // namespace

TEST(MapLoader, ObstaclesLoad)
{
  const MapLoadResult r = loadMapFromString(withObstacles("  - {id: box, polygon: [[1, -0.2], [1.5, -0.2], [1.5, 0.3], "
                                                          "[1, 0.3]], colour: grey}\n"
                                                          "  - {id: pillar, polygon: [[4, 1], [4.4, 1], [4.2, 1.4]]}\n"),
                                            "m.yaml");
  ASSERT_TRUE(r.ok()) << joined(r.errors);
  ASSERT_EQ(r.map->obstacles.size(), 2u);
  EXPECT_EQ(r.map->obstacles[0].id, "box");
  ASSERT_EQ(r.map->obstacles[0].polygon.size(), 4u);
  EXPECT_DOUBLE_EQ(r.map->obstacles[0].polygon[2].first, 1.5);
  EXPECT_DOUBLE_EQ(r.map->obstacles[0].polygon[2].second, 0.3);
  ASSERT_EQ(r.map->obstacles[0].unknown_keys.size(), 1u);
  EXPECT_EQ(r.map->obstacles[0].unknown_keys[0].first, "colour");
  EXPECT_EQ(r.map->obstacles[1].polygon.size(), 3u);
  for (const std::string& w : r.warnings)
    EXPECT_EQ(w.find("obstacles"), std::string::npos) << w;
  // Absent or empty: no obstacles.
  const MapLoadResult none = loadMapFromString(withObstacles(""), "m.yaml");
  ASSERT_TRUE(none.ok()) << joined(none.errors);
  EXPECT_TRUE(none.map->obstacles.empty());
  const MapLoadResult faculty = loadMap(std::string(CLN_SOURCE_DIR) + "/maps/faculty.yaml");
  ASSERT_TRUE(faculty.ok());
  EXPECT_TRUE(faculty.map->obstacles.empty());
}

TEST(MapLoader, ObstacleErrorsAllInOnePassExactFormat)
{
  const std::string text = withObstacles(
      "  - {polygon: [[0, 0], [1, 0], [1, 1]]}\n"                    // line 8
      "  - {id: short, polygon: [[0, 0], [1, 0]]}\n"                  // 9
      "  - {id: bad_point, polygon: [[0, 0], [1, .nan], [1, 1], 7]}\n"  // 10
      "  - {id: bowtie, polygon: [[0, 0], [1, 1], [1, 0], [0, 1]]}\n"   // 11
      "  - {id: short, polygon: [[5, 5], [6, 5], [6, 6]]}\n"           // 12
      "  - {id: nopoly}\n"                                            // 13
      "  - {id: flat, polygon: [[0, 0], [1, 1], [2, 2]]}\n"            // 14
      "  - {id: twice, polygon: [[0, 0], [1, 0], [1, 0], [0, 1]]}\n"   // 15
      "  - [1, 2]\n");                                                // 16
  const MapLoadResult r = loadMapFromString(text, "m.yaml");
  EXPECT_FALSE(r.ok());
  const std::vector<std::string> expected = {
    "m.yaml: obstacles[0]: id: missing required key (line 8)",
    "m.yaml: obstacles[1] (short): polygon: expected a list of at least 3 points [x, y], got a list [[0, 0], [1, 0]] (line 9)",
    "m.yaml: obstacles[2] (bad_point): polygon[1]: expected a point [x, y] of finite numbers, got a list [1, .nan] (line 10)",
    "m.yaml: obstacles[2] (bad_point): polygon[3]: expected a point [x, y] of finite numbers, got \"7\" (line 10)",
    "m.yaml: obstacles[3] (bowtie): polygon: self-intersecting: side 0-1 meets side 2-3 (line 11)",
    "m.yaml: obstacles[4] (short): id: duplicate id \"short\", already used by obstacles[1] (short) (line 12)",
    "m.yaml: obstacles[5] (nopoly): polygon: missing required key (line 13)",
    "m.yaml: obstacles[6] (flat): polygon: all points lie on one line (no area) (line 14)",
    "m.yaml: obstacles[7] (twice): polygon: points 1 and 2 coincide (line 15)",
    "m.yaml: obstacles[8]: expected a mapping {id, polygon: [[x, y], ...]}, got a list [1, 2] (line 16)",
  };
  for (const std::string& e : expected)
    EXPECT_TRUE(contains(r.errors, e)) << e << "\n--- got:\n" << joined(r.errors);
  EXPECT_EQ(r.errors.size(), expected.size()) << joined(r.errors);
  const MapLoadResult not_list = loadMapFromString(withObstacles("  box: 1\n"), "m.yaml");
  ASSERT_EQ(not_list.errors.size(), 1u) << joined(not_list.errors);
  EXPECT_EQ(not_list.errors[0].rfind("m.yaml: obstacles: expected a list of {id, polygon: [[x, y], ...]}, got", 0), 0u)
      << not_list.errors[0];
}

// Whatever the file holds, each message is one short line: ids, types and values are quoted cut,
// and binary content is refused before the parser sees it.
TEST(MapLoader, MessagesQuoteFileContentShortly)
{
  const std::string huge(5000, 'q');
  const MapLoadResult r = loadMapFromString(
      "ceiling_height: 2.9\nlamp_size: {length: 1.2, width: 0.3}\nlamps:\n  - {id: " + huge + ", x: 0, y: 0, yaw: 0}\n"
      "  - {id: " + huge + ", x: 1, y: 0, yaw: 0}\nnodes:\n  - {id: a, type: \"hall\\e[31m" + huge + "\", x: 0, y: 0}\n"
      "edges:\n  - {from: a, to: " + huge + ", lamps: [" + huge + "x]}\n",
      "m.yaml");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.errors.size(), 4u) << joined(r.errors).substr(0, 2000);
  for (const std::string& e : r.errors)
  {
    EXPECT_LT(e.size(), 200u) << e.substr(0, 400);
    EXPECT_EQ(e.find('\x1b'), std::string::npos) << e.substr(0, 400);
  }
  EXPECT_TRUE(contains(r.errors, "m.yaml: nodes[0] (a): type: unknown node type \"hall\\x1b[31m" + std::string(45, 'q') +
                                     "...\" (expected one of corridor, t_junction, corner, end_corridor, door, room) "
                                     "(line 7)"))
      << joined(r.errors).substr(0, 2000);

  std::string bytes(16384, 'a');
  bytes[1000] = '\0';
  const MapLoadResult bin = loadMapFromString(bytes, "b.yaml");
  EXPECT_EQ(bin.errors, std::vector<std::string>{ "b.yaml: not valid YAML text: the file is binary (NUL byte at offset 1000)" });
}
