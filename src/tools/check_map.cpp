// check_map [-q] [-v] MAP.yaml...: validates each map as the localization nodelet does. No ROS needed.
// Valid map: one line "MAP.yaml: N lamps, N nodes, N edges" on standard output (the path as given).
// Invalid: every problem on standard error, one per line, "MAP.yaml: <entry>: <key>: <what is wrong>".
// Warnings go to standard error as "MAP.yaml: warning: ..." and do not fail (-q hides them); -v adds
// the derived tags of every edge on standard output.
// Exit status: 0 when every map is valid, 1 when any is invalid, 2 on a usage error.

#include "ceiling_lamp_nav/map/topological_map.h"

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

namespace
{
using namespace ceiling_lamp_nav;


void usage(std::ostream& os)
{
  os << "usage: check_map [-q|--quiet] [-v|--verbose] MAP.yaml...\n"
        "Validates ceiling_lamp_nav map files as the localization nodelet does.\n"
        "  valid:   exit 0, \"MAP.yaml: N lamps, N nodes, N edges\" on standard output\n"
        "  invalid: exit 1, every problem on standard error, one per line:\n"
        "           \"MAP.yaml: <entry>: <key>: <what is wrong>\"\n"
        "  -q  do not print warnings (suspicious but legal content)\n"
        "  -v  also print the derived tags of every edge (length, lamps, spacing, doors)\n";
}

std::string joinOrDash(const std::vector<std::string>& v)
{
  if (v.empty())
    return "-";
  std::string s;
  for (const auto& x : v)
    s += (s.empty() ? "" : ",") + x;
  return s;
}

//! "FILE: rest" -> "FILE: warning: rest", so a warning cannot be mistaken for an error.
std::string asWarning(const std::string& line, const std::string& file)
{
  const std::string prefix = file + ": ";
  if (line.compare(0, prefix.size(), prefix) == 0)
    return prefix + "warning: " + line.substr(prefix.size());
  return "warning: " + line;
}

int checkMap(int argc, const char* const* argv, std::ostream& out, std::ostream& err)
{
  bool quiet = false, verbose = false, options_done = false;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i] ? argv[i] : "";
    if (!options_done && a == "--")
      options_done = true;
    else if (!options_done && (a == "-h" || a == "--help"))
    {
      usage(out);
      return 0;
    }
    else if (!options_done && (a == "-q" || a == "--quiet"))
      quiet = true;
    else if (!options_done && (a == "-v" || a == "--verbose"))
      verbose = true;
    else if (!options_done && a.size() > 1 && a[0] == '-')
    {
      err << "check_map: unknown option \"" << a << "\"\n";
      usage(err);
      return 2;
    }
    else
      files.push_back(a);
  }
  if (files.empty())
  {
    err << "check_map: no map file given\n";
    usage(err);
    return 2;
  }

  int status = 0;
  for (const std::string& file : files)
  {
    const MapLoadResult r = loadMap(file);
    for (const auto& e : r.errors)
      err << e << '\n';
    if (!quiet)
      for (const auto& w : r.warnings)
        err << asWarning(w, file) << '\n';
    if (!r.ok())
    {
      status = 1;
      continue;
    }
    const TopologicalMap& m = *r.map;
    out << file << ": " << m.lamps.size() << " lamps, " << m.nodes.size() << " nodes, " << m.edges.size()
        << " edges\n";
    if (verbose)
      for (const MapEdge& e : m.edges)
      {
        char buf[128];
        std::snprintf(buf, sizeof buf, "%.2f m, %zu lamps, mean spacing %.2f m", e.length, e.lampCount(),
                      e.mean_lamp_spacing);
        out << "  " << e.from << " -> " << e.to << ": " << buf << ", doors left " << joinOrDash(e.doors_left)
            << ", right " << joinOrDash(e.doors_right) << ", lamps " << joinOrDash(e.lamps) << '\n';
      }
  }
  out.flush();
  err.flush();
  return status;
}

}  // namespace

int main(int argc, char** argv)
{
  return checkMap(argc, argv, std::cout, std::cerr);
}
