#pragma once
//! @file json.h
//! @brief The one JSON string writer of the tools and reports (score_run, detect_lamps,
//! render_scenario_frame).

#include <string>

namespace ceiling_lamp_nav
{

//! @brief `s` as a quoted JSON string: `"` and `\` escaped, control characters as \u00XX.
std::string jsonString(const std::string& s);

}  // namespace ceiling_lamp_nav
