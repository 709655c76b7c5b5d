#pragma once
//! @file parameter_docs.h
//! @brief doc/parameters.md, generated from the parameter tables (localization_params.h,
//! vision_params.h, navigation_params.h) and the values the shipped config/*.yaml set. `print_params` writes it; a
//! unit test fails when the committed file differs, so the documentation cannot drift.

#include <string>

namespace ceiling_lamp_nav
{

//! @brief The Markdown text of doc/parameters.md for the package at `package_dir` (its
//! config/localization.yaml, config/vision.yaml and config/navigation.yaml give the "shipped"
//! column).
//! @throws std::runtime_error naming the file when a shipped config is invalid.
std::string parameterDocumentation(const std::string& package_dir);

}  // namespace ceiling_lamp_nav
