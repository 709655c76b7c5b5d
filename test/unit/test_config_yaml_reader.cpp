// The one YAML reading layer: message format, whole-file problems, typed values with their lines,
// key checks.
#include "ceiling_lamp_nav/config/yaml_reader.h"

#include "ceiling_lamp_nav/config/text_format.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

using namespace ceiling_lamp_nav;

namespace
{
YAML::Node parse(const std::string& text, YamlProblems& p)
{
  return parseYamlDocument(text, p);
}
}  // namespace

TEST(YamlProblems, FormatLeavesOutEmptyPartsAndGivesOneBasedLines)
{
  YAML::Mark m;
  m.line = 4;
  EXPECT_EQ(YamlProblems::format("f.yaml", "lamps[3] (L04)", "x", "expected a number", m),
            "f.yaml: lamps[3] (L04): x: expected a number (line 5)");
  EXPECT_EQ(YamlProblems::format("f.yaml", "", "seed", "must be >= 0", YAML::Mark::null_mark()), "f.yaml: seed: must be >= 0");
  EXPECT_EQ(YamlProblems::format("f.yaml", "camera", "", "bad", YAML::Mark::null_mark()), "f.yaml: camera: bad");
}

TEST(YamlDocument, EmptyInvalidAndSeveralDocumentsAreFileProblems)
{
  YamlProblems empty("e.yaml");
  EXPECT_FALSE(parse("# only a comment\n---\n", empty).IsDefined());
  ASSERT_EQ(empty.errors().size(), 1u);
  EXPECT_EQ(empty.errors()[0], "e.yaml: file is empty");

  YamlProblems allowed("e.yaml");
  EXPECT_TRUE(parseYamlDocument("", allowed, true).IsNull());
  EXPECT_TRUE(allowed.ok());

  YamlProblems bad("b.yaml");
  EXPECT_FALSE(parse("a: [1,\n", bad).IsDefined());
  ASSERT_EQ(bad.errors().size(), 1u);
  EXPECT_EQ(bad.errors()[0].rfind("b.yaml: not valid YAML: ", 0), 0u) << bad.errors()[0];
  EXPECT_NE(bad.errors()[0].find(" at line 2, column 1"), std::string::npos) << bad.errors()[0];

  YamlProblems two("t.yaml");
  EXPECT_FALSE(parse("a: 1\n---\nb: 2\n", two).IsDefined());
  EXPECT_EQ(two.errors().at(0), "t.yaml: holds 2 YAML documents; the file must be a single document");

  YamlProblems missing("/nonexistent_cln/x.yaml");
  EXPECT_FALSE(loadYamlFile("/nonexistent_cln/x.yaml", missing).IsDefined());
  EXPECT_EQ(missing.errors().at(0), "/nonexistent_cln/x.yaml: cannot open: No such file or directory");
}

TEST(YamlMap, NumbersAreStrictFiniteAndChecked)
{
  YamlProblems p("n.yaml");
  const YAML::Node root = parse("a: 1.5\nb: \"2\"\nc: .inf\nd: -3\ne: six\nf: 2.5\n", p);
  const YamlMap m(root, "", p);
  double v = 0.0;
  EXPECT_TRUE(m.number("a", v));
  EXPECT_EQ(v, 1.5);
  EXPECT_FALSE(m.number("b", v));  // quoted: a string
  EXPECT_FALSE(m.number("c", v));
  EXPECT_FALSE(m.number("d", v, false, NumberRule::nonNegative()));
  EXPECT_FALSE(m.number("e", v));
  long long i = 0;
  EXPECT_FALSE(m.integer("f", i));
  EXPECT_FALSE(m.number("absent", v));         // optional: no problem
  EXPECT_FALSE(m.number("absent2", v, true));  // required: a problem
  EXPECT_EQ(m.numberOr("absent", 7.0), 7.0);
  const std::vector<std::string> expected = {
    "n.yaml: b: expected a number, got the quoted string \"2\" (line 2)",
    "n.yaml: c: not a finite number: \".inf\" (line 3)",
    "n.yaml: d: must be >= 0, got \"-3\" (line 4)",
    "n.yaml: e: expected a number, got \"six\" (line 5)",
    "n.yaml: f: expected an integer, got \"2.5\" (line 6)",
    "n.yaml: absent2: missing required key (line 1)",
  };
  EXPECT_EQ(p.errors(), expected);
}

TEST(YamlMap, StringsBooleansAnglesAndNestedMappings)
{
  YamlProblems p("s.yaml");
  const YAML::Node root = parse("name: x\nempty: \"\"\nflag: yes\nbad_flag: maybe\nyaw_deg: 90\n"
                                "both: 1\nboth_deg: 2\ncamera: {mount: 3}\nlist: [1]\n",
                                p);
  const YamlMap m(root, "", p);
  std::string s;
  EXPECT_TRUE(m.string("name", s));
  EXPECT_EQ(s, "x");
  EXPECT_FALSE(m.string("empty", s));
  EXPECT_TRUE(m.booleanOr("flag", false));
  EXPECT_FALSE(m.booleanOr("bad_flag", false));
  EXPECT_NEAR(m.angle("yaw").value(), M_PI / 2, 1e-15);
  EXPECT_FALSE(m.angle("nothing").has_value());
  m.angle("both");
  const YamlMap cam = m.mapping("camera");
  EXPECT_EQ(cam.entry(), "camera");
  const YamlMap mount = cam.mapping("mount");  // a number, not a mapping
  EXPECT_FALSE(mount.isMap());
  const YamlMap list = m.mapping("list");
  EXPECT_FALSE(list.isMap());
  const std::vector<std::string> expected = {
    "s.yaml: empty: must not be empty (line 2)",
    "s.yaml: bad_flag: expected true or false, got \"maybe\" (line 4)",
    "s.yaml: both: give either both (rad) or both_deg, not both (line 6)",
    "s.yaml: camera: mount: expected a mapping, got \"3\" (line 8)",
    "s.yaml: list: expected a mapping, got a list [1] (line 9)",
  };
  EXPECT_EQ(p.errors(), expected);
}

TEST(YamlMap, UnknownKeysAreErrorsOrKeptWithAHint)
{
  YamlProblems strict("k.yaml");
  const YAML::Node root = parse("seed: 1\nsead: 2\nfoo: 3\nseed: 4\n", strict);
  YamlMap(root, "", strict).checkKeys({ "seed", "duration" }, UnknownKeyPolicy::Error);
  const std::vector<std::string> expected = {
    "k.yaml: sead: unknown key (did you mean \"seed\"?) (line 2)",
    "k.yaml: foo: unknown key (expected one of: seed, duration) (line 3)",
    "k.yaml: seed: duplicate key (only the first is used) (line 4)",
  };
  EXPECT_EQ(strict.errors(), expected);

  YamlProblems lenient("m.yaml");
  std::vector<std::pair<std::string, std::string>> kept;
  YamlMap(parse("lamps: []\nlamsp: 1\ncomment: hi\n", lenient), "", lenient)
      .checkKeys({ "lamps", "nodes" }, UnknownKeyPolicy::WarnIfClose, &kept);
  EXPECT_TRUE(lenient.ok());
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[1].first, "comment");
  EXPECT_EQ(kept[1].second, "hi");
  ASSERT_EQ(lenient.warnings().size(), 1u);
  EXPECT_EQ(lenient.warnings()[0], "m.yaml: lamsp: unknown key, ignored (did you mean \"lamps\"?) (line 2)");
}

TEST(YamlMap, ListEntryNamesCarryTheId)
{
  YamlProblems p("l.yaml");
  const YAML::Node root = parse("lamps: [{id: L04, x: 1}, {x: 2}, 3]\n", p);
  EXPECT_EQ(yamlListEntryName("lamps", 0, root["lamps"][0]), "lamps[0] (L04)");
  EXPECT_EQ(yamlListEntryName("lamps", 1, root["lamps"][1]), "lamps[1]");
  EXPECT_EQ(yamlListEntryName("lamps", 2, root["lamps"][2]), "lamps[2]");
}

TEST(YamlValues, DescribeQuotesShortly)
{
  EXPECT_EQ(describeYaml(YAML::Load("abc")), "\"abc\"");
  EXPECT_EQ(describeYaml(YAML::Node()), "no value (null)");
  const std::string longlist = describeYaml(YAML::Load("[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22]"));
  EXPECT_LE(longlist.size(), 70u);
  EXPECT_EQ(longlist.substr(longlist.size() - 3), "...");
  EXPECT_EQ(closestKey("ceiling_heigth", { "lamps", "ceiling_height" }), "ceiling_height");
  EXPECT_EQ(closestKey("zzz", { "lamps" }), "");
}

TEST(TextExcerpt, ShortPrintableAndCutWithAnEllipsis)
{
  EXPECT_EQ(printableExcerpt("abc"), "abc");
  EXPECT_EQ(quotedExcerpt("L04"), "\"L04\"");
  EXPECT_EQ(printableExcerpt("a\tb\nc\r\x1b[31m\x7f"), "a\\tb\\nc\\r\\x1b[31m\\x7f");
  EXPECT_EQ(printableExcerpt(std::string("n\0l", 3)), "n\\x00l");
  EXPECT_EQ(printableExcerpt("L\xc3\xa4mpe"), "L\xc3\xa4mpe");            // UTF-8 kept
  EXPECT_EQ(printableExcerpt("L\xe9mpe \xc0\x80"), "L\\xe9mpe \\xc0\\x80");  // Latin-1, overlong NUL
  EXPECT_EQ(printableExcerpt("\xed\xa0\x80"), "\\xed\\xa0\\x80");           // a surrogate is no character
  EXPECT_EQ(printableExcerpt(std::string(60, 'x')), std::string(60, 'x'));
  EXPECT_EQ(printableExcerpt(std::string(61, 'x')), std::string(57, 'x') + "...");
  EXPECT_EQ(printableExcerpt(std::string(100, 'x'), 10), "xxxxxxx...");
  // Cut between characters and escapes, never inside one: 57 characters of "ä" (2 bytes each).
  std::string umlauts;
  for (int i = 0; i < 100; ++i)
    umlauts += "\xc3\xa4";
  EXPECT_EQ(printableExcerpt(umlauts), umlauts.substr(0, 2 * 57) + "...");
  EXPECT_EQ(printableExcerpt(std::string(100, '\x01'), 12), "\\x01\\x01...");
}

TEST(TextExcerpt, NonTextIsDescribedWithWhereItStarts)
{
  EXPECT_EQ(describeNonText(""), "");
  EXPECT_EQ(describeNonText("a: 1\n\tb: L\xc3\xa4mpe\r\n"), "");
  EXPECT_EQ(describeNonText("\xef\xbb\xbf" "a: 1\n"), "");                    // UTF-8 byte order mark
  EXPECT_EQ(describeNonText(std::string("\xff\xfe" "a\0:\0", 6)), "");      // UTF-16: left to the parser
  EXPECT_EQ(describeNonText(std::string("abc\0def", 7)), "the file is binary (NUL byte at offset 3)");
  EXPECT_EQ(describeNonText("a: 1\nb: caf\xe9\n"),
            "invalid UTF-8 byte 0xe9 at line 2, column 7 (YAML files must be UTF-8; was it saved as Latin-1?)");
  EXPECT_EQ(describeNonText("a: \xc3\xa4\xc3\xa4\x1b\n"), "control character 0x1b at line 1, column 6");
  std::mt19937 rng(3);
  std::string noise(4096, 'x');
  for (char& c : noise)
    c = static_cast<char>(0x80 + rng() % 128);  // no NUL, nearly all invalid UTF-8
  EXPECT_EQ(describeNonText(noise).rfind("the file is binary (", 0), 0u) << describeNonText(noise);
}

TEST(YamlDocument, BinaryAndHugeContentGiveOneShortError)
{
  YamlProblems bin("b.yaml");
  EXPECT_FALSE(parse(std::string("a: 1\n\0\0\0", 8), bin).IsDefined());
  ASSERT_EQ(bin.errors().size(), 1u);
  EXPECT_EQ(bin.errors()[0], "b.yaml: not valid YAML text: the file is binary (NUL byte at offset 5)");

  YamlProblems latin("l.yaml");
  EXPECT_FALSE(parse("id: L\xe9mpe\n", latin).IsDefined());
  ASSERT_EQ(latin.errors().size(), 1u);
  EXPECT_EQ(latin.errors()[0].rfind("l.yaml: not valid YAML text: invalid UTF-8 byte 0xe9 at line 1, column 6", 0), 0u)
      << latin.errors()[0];

  // The parser's own message may carry a byte of the text: escaped.
  YamlProblems esc("e.yaml");
  EXPECT_FALSE(parse("a: \"\\\xc3\xa4\"\n", esc).IsDefined());
  ASSERT_EQ(esc.errors().size(), 1u);
  EXPECT_EQ(esc.errors()[0], "e.yaml: not valid YAML: unknown escape character: \\xc3 at line 1, column 7");

  // Values, keys and ids from the file are quoted shortly.
  const std::string huge(20000, '0');
  EXPECT_EQ(describeYaml(YAML::Load(huge)), "\"" + std::string(57, '0') + "...\"");
  EXPECT_EQ(describeYaml(YAML::Load("'" + huge + "'")), "the quoted string \"" + std::string(57, '0') + "...\"");
  YamlProblems keys("k.yaml");
  const std::string long_key(1000, 'k');  // an implicit key has at most 1024 characters
  const YAML::Node root = parse(long_key + ": 1\nlamps: [{id: " + huge + "}]\nc: 1" + huge + "\n", keys);
  ASSERT_TRUE(root.IsMap());
  YamlMap(root, "", keys).checkKeys({ "lamps", "c" }, UnknownKeyPolicy::Error);
  double c = 0.0;
  YamlMap(root, "", keys).number("c", c);
  const std::string entry = yamlListEntryName("lamps", 0, root["lamps"][0]);
  EXPECT_EQ(entry, "lamps[0] (" + std::string(21, '0') + "...)");
  ASSERT_EQ(keys.errors().size(), 2u);
  for (const std::string& e : keys.errors())
    EXPECT_LT(e.size(), 200u) << e.substr(0, 300);
}
