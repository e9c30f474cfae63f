/// @file json.h
/// A tiny JSON writer for the command-line tools' one-line results (no parser: the tools only emit JSON).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace lifelong_nav
{
/// JSON string literal for `s`, quotes included.
inline std::string jsonQuote(const std::string& s)
{
  std::string out = "\"";
  for (unsigned char c : s)
  {
    switch (c)
    {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20)
        {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        }
        else
          out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

/// A JSON number; non-finite values become null (JSON has no NaN).
inline std::string jsonNumber(double v)
{
  if (!std::isfinite(v))
    return "null";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

/// Builds one JSON object with keys in insertion order.
class JsonObject
{
public:
  JsonObject& raw(const std::string& key, const std::string& json)
  {
    fields_.push_back(jsonQuote(key) + ":" + json);
    return *this;
  }
  JsonObject& add(const std::string& key, const std::string& v)
  {
    return raw(key, jsonQuote(v));
  }
  JsonObject& add(const std::string& key, const char* v)
  {
    return raw(key, jsonQuote(v));
  }
  JsonObject& add(const std::string& key, double v)
  {
    return raw(key, jsonNumber(v));
  }
  JsonObject& add(const std::string& key, int v)
  {
    return raw(key, std::to_string(v));
  }
  JsonObject& add(const std::string& key, long long v)
  {
    return raw(key, std::to_string(v));
  }
  JsonObject& add(const std::string& key, bool v)
  {
    return raw(key, v ? "true" : "false");
  }
  JsonObject& addNull(const std::string& key)
  {
    return raw(key, "null");
  }
  JsonObject& add(const std::string& key, const std::vector<std::string>& v)
  {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i)
      s += (i ? "," : "") + jsonQuote(v[i]);
    return raw(key, s + "]");
  }
  std::string str() const
  {
    std::string s = "{";
    for (size_t i = 0; i < fields_.size(); ++i)
      s += (i ? "," : "") + fields_[i];
    return s + "}";
  }

private:
  std::vector<std::string> fields_;
};
}  // namespace lifelong_nav
