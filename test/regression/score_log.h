#pragma once
// Keeps the "[score] " lines a test prints in its gtest XML report as well: rostest copies a
// report's <system-out> into its own results (test_results/ceiling_lamp_nav/*.xml), where
// scripts/test.sh collects the figures; gtest itself writes no <system-out>.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

namespace ceiling_lamp_nav
{
namespace test
{
inline std::string& scoreLog()
{
  static std::string log;
  return log;
}

//! Prints `text` (lines starting "[score] ") and keeps it for the XML report.
inline void printScore(const std::string& text)
{
  std::cout << text << std::flush;
  scoreLog() += text;
}

//! After RUN_ALL_TESTS: adds the kept lines as <system-out> to the gtest XML report, if any.
inline void addScoreLogToXmlReport()
{
  std::string target = ::testing::GTEST_FLAG(output);
  if (scoreLog().empty() || target.rfind("xml:", 0) != 0)
    return;
  target = target.substr(4);
  std::ifstream in(target);
  if (!in)
    return;  // a directory or no report: nothing to amend
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string xml = buffer.str();
  const auto at = xml.rfind("</testsuite>");
  if (at == std::string::npos)
    return;
  std::string text = scoreLog();
  for (std::size_t p; (p = text.find("]]>")) != std::string::npos;)
    text.replace(p, 3, "]] >");
  xml.insert(at, "  <system-out><![CDATA[\n" + text + "]]></system-out>\n  ");
  std::ofstream out(target, std::ios::trunc);
  out << xml;
}
}  // namespace test
}  // namespace ceiling_lamp_nav
