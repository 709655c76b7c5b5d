#pragma once
//! @file yaml_reader.h
//! @brief The one YAML reading layer of the package: maps (maps/*.yaml), simulation scenarios
//! and the parameter files (config/*.yaml) are all read through it, so that every problem is
//! reported the same way and all of a file's problems are reported in one pass:
//!
//!     FILE: <entry>: <key>: <what is wrong> (line N)
//!
//! `<entry>` names the list item or mapping the key belongs to (`lamps[3] (L04)`, `camera.modes.low`)
//! and is left out at the top level; `<key>` is left out when the problem is the entry itself;
//! the line is 1-based and left out when unknown. A problem of the whole file is `FILE: <what>`
//! (`cannot open: No such file or directory`, `file is empty`, `not valid YAML: ... at line N,
//! column M`, or `not valid YAML text: the file is binary (NUL byte at offset N)` for content that
//! is not UTF-8 text, refused before the parser sees it). Messages quote the offending value
//! (describeYaml()); whatever comes from the file (values, keys, ids) is quoted short and printable
//! (printableExcerpt(), text_format.h), so each message stays one short line.
//!
//! Numbers follow the YAML 1.2 core schema: plain scalars only, so `"1.2"` in quotes is a string;
//! `.inf` and `.nan` are numbers but not finite, and every reader here wants finite numbers.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief The errors and warnings found in one file, formatted as the file header describes.
class YamlProblems
{
public:
  //! @param file how messages name the file (its path, or "--set" for command-line values)
  explicit YamlProblems(std::string file) : file_(std::move(file)) {}

  void error(const std::string& entry, const std::string& key, const std::string& what,
             const YAML::Mark& mark = YAML::Mark::null_mark());
  void warn(const std::string& entry, const std::string& key, const std::string& what,
            const YAML::Mark& mark = YAML::Mark::null_mark());
  //! @brief A problem of the file as a whole: "FILE: what".
  void fileError(const std::string& what) { errors_.push_back(file_ + ": " + what); }

  bool ok() const { return errors_.empty(); }
  const std::vector<std::string>& errors() const { return errors_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  const std::string& file() const { return file_; }
  //! @brief Every error, one per line.
  std::string joinedErrors() const;

  //! @brief "FILE: entry: key: what (line N)" with the empty parts left out.
  static std::string format(const std::string& file, const std::string& entry, const std::string& key,
                            const std::string& what, const YAML::Mark& mark);

private:
  std::string file_;
  std::vector<std::string> errors_, warnings_;
};

//! @brief The offending value as messages quote it: "abc", the quoted string "1.2", no value
//! (null), a list [...], a mapping {...} (at most 60 printable characters, see printableExcerpt()).
std::string describeYaml(const YAML::Node& node);
//! @brief Flow-style YAML text of a node, on one line, cut to max_len characters (printableExcerpt()).
std::string flowYaml(const YAML::Node& node, std::size_t max_len = 60);
//! @brief Levenshtein distance (for "did you mean" hints on misspelt keys).
std::size_t editDistance(const std::string& a, const std::string& b);
//! @brief The known key closest to `key` within a small edit distance, empty when none is.
std::string closestKey(const std::string& key, const std::vector<std::string>& known);

//! @brief Reads a whole file. On failure adds "FILE: cannot open: <reason>" and returns nullopt.
std::optional<std::string> readTextFile(const std::string& path, YamlProblems& problems);

//! @brief Parses text that must hold exactly one YAML document with content. On failure adds
//! "not valid YAML: <parser message> at line N, column M", "not valid YAML text: <why>" (binary
//! or not UTF-8, describeNonText()), "file is empty" or "holds N YAML documents" and returns an
//! undefined node. With `allow_empty` a file without content is no
//! error and reads as a null node (a parameter file that sets nothing).
YAML::Node parseYamlDocument(const std::string& text, YamlProblems& problems, bool allow_empty = false);
//! @brief readTextFile() + parseYamlDocument().
YAML::Node loadYamlFile(const std::string& path, YamlProblems& problems, bool allow_empty = false);

//! @brief Whether a node is a plain-scalar number (YAML core schema); `out` set when it is
//! finite. Returns nullopt for a non-number, false for a non-finite number, true otherwise.
std::optional<bool> parseYamlNumber(const YAML::Node& node, double* out);

//! @brief What a number must satisfy, with the words messages use ("positive", ">= 0", "in [0, 1]").
struct NumberRule
{
  std::string need;                          //!< empty: any finite number
  std::function<bool(double)> ok;            //!< null: any finite number
  static NumberRule any() { return {}; }
  static NumberRule positive();
  static NumberRule nonNegative();
  static NumberRule fraction();  //!< in [0, 1]
  //! @brief in [lo, hi] (or open ends), e.g. "in (-0.5, 0.5)"
  static NumberRule interval(double lo, double hi, bool lo_open = false, bool hi_open = false);
};

//! @brief How checkKeys() treats a key that the schema does not know.
enum class UnknownKeyPolicy
{
  Error,       //!< an error (typos in scenario and parameter files must not pass silently)
  WarnIfClose  //!< kept; a warning only when it looks like a misspelt known key (maps: contract)
};

//! @brief A mapping of the document being read, named for messages, reporting into `problems`.
//! Lookups never create "zombie" nodes (yaml-cpp throws on those), so any document can be read.
class YamlMap
{
public:
  //! @param node the mapping (an undefined or null node reads as an empty mapping)
  //! @param entry how messages name it ("" at the top level, "camera.exposure", "lamps[3] (L04)")
  YamlMap(const YAML::Node& node, std::string entry, YamlProblems& problems);

  const YAML::Node& node() const { return node_; }
  const std::string& entry() const { return entry_; }
  YamlProblems& problems() const { return *problems_; }
  //! @brief False when the node is neither a mapping nor absent/null (reported by mapping()).
  bool isMap() const { return node_.IsMap(); }

  bool has(const std::string& key) const { return child(key).IsDefined(); }
  //! @brief The value at key, an undefined node when absent.
  YAML::Node child(const std::string& key) const;
  //! @brief Where the key stands (its line), else where the mapping starts.
  YAML::Mark keyMark(const std::string& key) const;
  //! @brief The nested mapping at key, named "<entry>.<key>"; a value that is not a mapping is
  //! reported and reads as empty.
  YamlMap mapping(const std::string& key) const;

  //! @brief Reports duplicate keys, and unknown keys per `policy`; with WarnIfClose they are
  //! kept in `unknown` if given, as (key, value as flow YAML).
  void checkKeys(const std::vector<std::string>& known, UnknownKeyPolicy policy,
                 std::vector<std::pair<std::string, std::string>>* unknown = nullptr) const;

  //! @brief A finite number satisfying `rule`. Absent: false (an error when `required`).
  bool number(const std::string& key, double& out, bool required = false,
              const NumberRule& rule = NumberRule::any()) const;
  //! @brief number() with a default when absent or invalid.
  double numberOr(const std::string& key, double def, const NumberRule& rule = NumberRule::any()) const;
  //! @brief An integer (a number without fraction) satisfying `rule`.
  bool integer(const std::string& key, long long& out, bool required = false,
               const NumberRule& rule = NumberRule::any()) const;
  //! @brief A scalar, non-empty unless allow_empty.
  bool string(const std::string& key, std::string& out, bool required = false, bool allow_empty = false) const;
  std::string stringOr(const std::string& key, const std::string& def) const;
  //! @brief true/false (also yes/no, on/off as YAML 1.1 readers accept them).
  bool boolean(const std::string& key, bool& out, bool required = false) const;
  bool booleanOr(const std::string& key, bool def) const;
  //! @brief An angle given as `key` (rad) or `key_deg` (deg, converted); nullopt when neither
  //! is given, and an error when both are.
  std::optional<double> angle(const std::string& key) const;

  //! @brief Reports a problem of this mapping's `key` ("" for the mapping itself) at its line.
  void error(const std::string& key, const std::string& what) const;
  void error(const std::string& key, const std::string& what, const YAML::Mark& mark) const;
  void warn(const std::string& key, const std::string& what) const;

private:
  YAML::Node node_;
  std::string entry_;
  YamlProblems* problems_;
};

//! @brief "lamps[3] (L04)" when the item has a non-empty scalar `id_key` (cut to 24 characters),
//! else "lamps[3]".
std::string yamlListEntryName(const std::string& list, std::size_t index, const YAML::Node& item,
                              const char* id_key = "id");

}  // namespace ceiling_lamp_nav
