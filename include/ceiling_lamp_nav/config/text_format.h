#pragma once
//! @file text_format.h
//! @brief printf-style formatting into a std::string, the one helper of the reports, the tools and
//! the randomized worlds' YAML writer (no fixed buffer: any length).

#include <string>

namespace ceiling_lamp_nav
{

//! @brief `format` with its arguments, as std::snprintf would write it.
std::string formatString(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace ceiling_lamp_nav
