#include "lifelong_nav/text.h"

#include <algorithm>
#include <cstdio>

namespace lifelong_nav
{
namespace
{
/// Length of the valid UTF-8 sequence starting at text[i], or 0 when it is not one.
size_t utf8SequenceLength(const std::string& text, size_t i)
{
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80)
    return 1;
  size_t len = 0;
  unsigned char lo = 0x80, hi = 0xbf;  // allowed range of the second byte (RFC 3629, table 3-7 of Unicode)
  if (c >= 0xc2 && c <= 0xdf)
    len = 2;
  else if (c >= 0xe0 && c <= 0xef)
  {
    len = 3;
    if (c == 0xe0)
      lo = 0xa0;  // overlong
    else if (c == 0xed)
      hi = 0x9f;  // surrogates
  }
  else if (c >= 0xf0 && c <= 0xf4)
  {
    len = 4;
    if (c == 0xf0)
      lo = 0x90;  // overlong
    else if (c == 0xf4)
      hi = 0x8f;  // above U+10FFFF
  }
  else
    return 0;
  if (i + len > text.size())
    return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi)
    return 0;
  for (size_t k = 2; k < len; ++k)
    if (byte(i + k) < 0x80 || byte(i + k) > 0xbf)
      return 0;
  return len;
}

bool isNameChar(unsigned char c)
{
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
}
}  // namespace

bool isValidName(const std::string& name)
{
  if (name.empty() || name.size() > kMaxNameLength)
    return false;
  for (unsigned char c : name)
    if (!isNameChar(c))
      return false;
  return true;
}

std::string printable(const std::string& text, size_t max_bytes)
{
  std::string out;
  size_t i = 0;
  while (i < text.size())
  {
    if (out.size() >= max_bytes)
    {
      out += "... (" + std::to_string(text.size()) + " bytes)";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const size_t len = utf8SequenceLength(text, i);
    if (len == 0 || c < 0x20 || c == 0x7f)
    {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
      ++i;
      continue;
    }
    out.append(text, i, len);
    i += len;
  }
  return out;
}

std::string quoted(const std::string& text, size_t max_bytes)
{
  return "'" + printable(text, max_bytes) + "'";
}

size_t firstInvalidUtf8(const std::string& text)
{
  size_t i = 0;
  while (i < text.size())
  {
    const size_t len = utf8SequenceLength(text, i);
    if (len == 0)
      return i;
    i += len;
  }
  return std::string::npos;
}

bool hasControlCharacter(const std::string& text)
{
  for (unsigned char c : text)
    if (c < 0x20 || c == 0x7f)
      return true;
  return false;
}

std::string fixedDecimal(double value, int digits)
{
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", std::max(0, std::min(digits, 17)), value);
  return buf;
}
}  // namespace lifelong_nav
