#include "ceiling_lamp_nav/config/text_format.h"

#include <cstdarg>
#include <cstdint>
#include <cstdio>

namespace ceiling_lamp_nav
{

namespace
{
//! Length of the valid UTF-8 sequence of 2 to 4 bytes starting at `i` (no overlong forms, no
//! surrogates, nothing above U+10FFFF), 0 when the bytes there are not one.
std::size_t utf8SequenceLength(const std::string& s, std::size_t i)
{
  const auto at = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = at(i);
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF)
    n = 2;
  else if (c >= 0xE0 && c <= 0xEF)
  {
    n = 3;
    lo = c == 0xE0 ? 0xA0 : 0x80;
    hi = c == 0xED ? 0x9F : 0xBF;
  }
  else if (c >= 0xF0 && c <= 0xF4)
  {
    n = 4;
    lo = c == 0xF0 ? 0x90 : 0x80;
    hi = c == 0xF4 ? 0x8F : 0xBF;
  }
  if (n == 0 || i + n > s.size() || at(i + 1) < lo || at(i + 1) > hi)
    return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (at(i + k) < 0x80 || at(i + k) > 0xBF)
      return 0;
  return n;
}

//! A C0 control character other than tab, line feed and carriage return, or DEL: not allowed in
//! a YAML stream, and nothing a terminal should be sent.
bool isControl(unsigned char c)
{
  return (c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F;
}

bool startsWithUtf16Or32Bom(const std::string& s)
{
  return s.rfind("\xFF\xFE", 0) == 0 || s.rfind("\xFE\xFF", 0) == 0 ||
         s.rfind(std::string("\x00\x00\xFE\xFF", 4), 0) == 0;
}

std::string lineColumn(const std::string& s, std::size_t offset)
{
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset; ++i)
  {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c == '\n')
    {
      ++line;
      column = 1;
    }
    else if ((c & 0xC0) != 0x80)  // not a continuation byte: a new character
      ++column;
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}
}  // namespace

std::string formatString(const char* format, ...)
{
  va_list args;
  va_start(args, format);
  va_list again;
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  std::string out;
  if (n > 0)
  {
    out.resize(static_cast<std::size_t>(n));
    std::vsnprintf(out.data(), out.size() + 1, format, again);
  }
  va_end(again);
  return out;
}

std::string printableExcerpt(const std::string& text, std::size_t max_chars)
{
  const std::size_t room = max_chars > 3 ? max_chars - 3 : 0;  // what is kept when "..." is added
  std::string out;
  std::size_t chars = 0, keep = 0;
  for (std::size_t i = 0; i < text.size();)
  {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    std::string piece;      // what the message shows for the bytes at i
    std::size_t step = 1;   // how many bytes it stands for
    std::size_t width = 1;  // how many characters it takes
    if (c == '\n' || c == '\t' || c == '\r')
    {
      piece = c == '\n' ? "\\n" : c == '\t' ? "\\t" : "\\r";
      width = 2;
    }
    else if (c < 0x80 && !isControl(c))
      piece = std::string(1, static_cast<char>(c));
    else if ((step = c < 0x80 ? 0 : utf8SequenceLength(text, i)) > 0)
      piece = text.substr(i, step);
    else
    {
      piece = formatString("\\x%02x", c);
      step = 1;
      width = 4;
    }
    if (chars + width > max_chars)
    {
      out.resize(keep);
      return out + "...";
    }
    out += piece;
    chars += width;
    if (chars <= room)
      keep = out.size();
    i += step;
  }
  return out;
}

std::string quotedExcerpt(const std::string& text, std::size_t max_chars)
{
  return "\"" + printableExcerpt(text, max_chars) + "\"";
}

std::string describeNonText(const std::string& bytes)
{
  if (bytes.empty() || startsWithUtf16Or32Bom(bytes))
    return "";
  const std::size_t nul = bytes.find('\0');
  if (nul != std::string::npos)
    return "the file is binary (NUL byte at offset " + std::to_string(nul) + ")";
  std::size_t bad = 0, first_bad = std::string::npos;
  for (std::size_t i = 0; i < bytes.size();)
  {
    const unsigned char c = static_cast<unsigned char>(bytes[i]);
    const std::size_t n = c < 0x80 ? (isControl(c) ? 0 : 1) : utf8SequenceLength(bytes, i);
    if (n == 0 && first_bad == std::string::npos)
      first_bad = i;
    bad += n == 0 ? 1 : 0;
    i += n == 0 ? 1 : n;
  }
  if (bad == 0)
    return "";
  // A tenth of the bytes (and more than a stray few): no text saved in a wrong encoding would do that.
  if (bad >= 16 && bad * 10 >= bytes.size())
    return "the file is binary (" + std::to_string(bad * 100 / bytes.size()) +
           "% of its bytes are control characters or not UTF-8)";
  const unsigned char c = static_cast<unsigned char>(bytes[first_bad]);
  if (c < 0x80)
    return formatString("control character 0x%02x at ", c) + lineColumn(bytes, first_bad);
  return formatString("invalid UTF-8 byte 0x%02x at ", c) + lineColumn(bytes, first_bad) +
         " (YAML files must be UTF-8; was it saved as Latin-1?)";
}

}  // namespace ceiling_lamp_nav
