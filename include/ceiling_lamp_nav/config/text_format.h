#pragma once
//! @file text_format.h
//! @brief printf-style formatting into a std::string, the one helper of the reports, the tools and
//! the randomized worlds' YAML writer (no fixed buffer: any length); and the short, printable
//! excerpts of file content that messages quote, so that no message carries a whole file or raw bytes.

#include <cstddef>
#include <string>

namespace ceiling_lamp_nav
{

//! @brief `format` with its arguments, as std::snprintf would write it.
std::string formatString(const char* format, ...) __attribute__((format(printf, 1, 2)));

//! @brief `text` as a message quotes it: on one line, at most `max_chars` characters (a UTF-8
//! character counts one), each control character and each byte that is not part of valid UTF-8
//! written as an escape (`\n`, `\t`, `\x00`, `\xe9`), and cut with "..." at the end when longer.
std::string printableExcerpt(const std::string& text, std::size_t max_chars = 60);
//! @brief printableExcerpt() in double quotes: `"abc"`.
std::string quotedExcerpt(const std::string& text, std::size_t max_chars = 60);

//! @brief Why `bytes` is not UTF-8 text (a YAML stream must be), empty when it is:
//! "the file is binary (NUL byte at offset 1234)", "the file is binary (37% of its bytes are control
//! characters or not UTF-8)", "invalid UTF-8 byte 0xe9 at line 2, column 15 (...)" or "control
//! character 0x1b at line 3, column 1". Offsets are 0-based bytes, lines and columns 1-based
//! (columns in characters). A stream that starts with a UTF-16 or UTF-32 byte order mark is left
//! to the YAML parser, which decodes it.
std::string describeNonText(const std::string& bytes);

}  // namespace ceiling_lamp_nav
