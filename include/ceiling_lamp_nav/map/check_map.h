#pragma once
//! @file check_map.h
//! @brief The `check_map` command-line tool as a function, so tests run it in-process.

#include <ostream>

namespace ceiling_lamp_nav
{

//! @brief `check_map [-q] [-v] MAP.yaml...`: validates each map as the localization nodelet does.
//! Valid map: one line "MAP.yaml: N lamps, N nodes, N edges" on `out` (the path as given).
//! Invalid: every problem on `err`, one per line, "MAP.yaml: <entry>: <key>: <what is wrong>".
//! Warnings go to `err` as "MAP.yaml: warning: ..." and do not fail (-q hides them); -v adds
//! the derived tags of every edge on `out`.
//! @return 0 when every map is valid, 1 when any is invalid, 2 on a usage error.
int checkMapMain(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace ceiling_lamp_nav
