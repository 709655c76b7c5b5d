#include "ceiling_lamp_nav/config/json.h"

#include <cstdio>

namespace ceiling_lamp_nav
{

std::string jsonString(const std::string& s)
{
  std::string out = "\"";
  for (unsigned char c : s)
  {
    if (c == '"' || c == '\\')
    {
      out += '\\';
      out += static_cast<char>(c);
    }
    else if (c < 0x20)
    {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      out += buf;
    }
    else
      out += static_cast<char>(c);
  }
  return out + "\"";
}

}  // namespace ceiling_lamp_nav
