// The YAML value rules both file loaders share (include/lifelong_nav/yaml_rules.h, docs/map_format.md "Values").
#include "lifelong_nav/yaml_rules.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/eventhandler.h>

#include "lifelong_nav/text.h"

namespace lifelong_nav
{
namespace yaml
{
namespace
{
const char kStrTag[] = "tag:yaml.org,2002:str";

bool isDigit(char c)
{
  return c >= '0' && c <= '9';
}

/// Whether text[i..] from `i` is one or more characters accepted by `pred`; advances `i`.
template <typename Pred>
bool span(const std::string& text, size_t& i, Pred pred)
{
  const size_t start = i;
  while (i < text.size() && pred(text[i]))
    ++i;
  return i > start;
}

/// [-+]? ( \.[0-9]+ | [0-9]+ ( \.[0-9]* )? ) ( [eE] [-+]? [0-9]+ )? — YAML's decimal integers and floats.
bool isDecimal(const std::string& text)
{
  size_t i = 0;
  if (i < text.size() && (text[i] == '-' || text[i] == '+'))
    ++i;
  if (i < text.size() && text[i] == '.')
  {
    ++i;
    if (!span(text, i, isDigit))
      return false;
  }
  else
  {
    if (!span(text, i, isDigit))
      return false;
    if (i < text.size() && text[i] == '.')
    {
      ++i;
      span(text, i, isDigit);
    }
  }
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E'))
  {
    ++i;
    if (i < text.size() && (text[i] == '-' || text[i] == '+'))
      ++i;
    if (!span(text, i, isDigit))
      return false;
  }
  return i == text.size();
}

bool isInfOrNan(const std::string& text)
{
  std::string t = text;
  if (!t.empty() && (t[0] == '-' || t[0] == '+'))
    t = t.substr(1);
  for (const char* w : {".inf", ".Inf", ".INF"})
    if (t == w)
      return true;
  for (const char* w : {".nan", ".NaN", ".NAN"})
    if (text == w)
      return true;
  return false;
}

bool isPrefixedInteger(const std::string& text)
{
  if (text.size() < 3 || text[0] != '0')
    return false;
  size_t i = 2;
  if (text[1] == 'o')
    return span(text, i, [](char c) { return c >= '0' && c <= '7'; }) && i == text.size();
  if (text[1] == 'x')
    return span(text, i, [](char c) { return isDigit(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F'); }) &&
           i == text.size();
  return false;
}

/// Receives parser events and keeps none: documentCount() only needs the document boundaries.
class IgnoreEvents : public YAML::EventHandler
{
public:
  void OnDocumentStart(const YAML::Mark&) override
  {}
  void OnDocumentEnd() override
  {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override
  {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override
  {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override
  {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override
  {}
  void OnSequenceEnd() override
  {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override
  {}
  void OnMapEnd() override
  {}
};

/// 0, 1 or 2 (meaning "more than one"). Never asks the parser for a third document: yaml-cpp 0.7's LoadAll loops
/// forever, allocating, on text such as ", a:" whose next document never advances the parser (found by
/// test/fuzz/fuzz_world; the input is kept in test/fuzz/regressions/).
int documentCount(const std::string& text)
{
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  IgnoreEvents ignore;
  int n = 0;
  while (n < 2 && parser.HandleNextDocument(ignore))
    ++n;
  return n;
}

const char* shapeOf(const YAML::Node& n)
{
  if (n.IsSequence())
    return "a list";
  if (n.IsMap())
    return "a mapping";
  if (n.IsNull())
    return "null";
  return "a scalar";
}

/// The text of a string-valued scalar, by the rules of string(); `expected` says what was wanted ("a string").
std::string stringText(const YAML::Node& value, const std::string& label, const Where& where, const char* expected)
{
  if (!value)
    where.fail(label + " is missing");
  if (!value.IsScalar())
    where.fail(label + " is " + shapeOf(value) + "; " + expected + " is expected");
  const std::string& text = value.Scalar();
  const std::string& tag = value.Tag();
  if (tag == "?")
  {
    if (plainIsNonString(text))
    {
      const char* kind = (isDecimal(text) || isPrefixedInteger(text) || isInfOrNan(text)) ? "a number" : "a boolean";
      where.fail(label + " is " + kind + " (" + quoted(text) + "); " + expected +
                 " is expected (quote it to mean the text)");
    }
  }
  else if (tag != "!" && tag != kStrTag)
    where.fail(label + " has the tag " + quoted(tag) + "; " + expected + " is expected");
  if (hasControlCharacter(text))
    where.fail(label + " holds a control character: " + quoted(text));
  return text;
}
}  // namespace

void Where::fail(const std::string& what) const
{
  thrower_(prefix_ + ": " + what);
  std::abort();  // unreachable: a Thrower throws
}

bool plainIsNonString(const std::string& text)
{
  for (const char* w : {"", "~", "null", "Null", "NULL", "true", "True", "TRUE", "false", "False", "FALSE"})
    if (text == w)
      return true;
  return isDecimal(text) || isPrefixedInteger(text) || isInfOrNan(text);
}

YAML::Node parseDocument(const std::string& text, const Where& file)
{
  const auto lineOf = [&](size_t offset) {
    size_t line = 1;
    for (size_t i = 0; i < offset; ++i)
      line += text[i] == '\n';
    return std::to_string(line);
  };
  const size_t bad = firstInvalidUtf8(text);
  if (bad != std::string::npos)
  {
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02x", static_cast<unsigned char>(text[bad]));
    file.fail(std::string("not UTF-8 text: byte ") + byte + " at line " + lineOf(bad) + " (a YAML file is text)");
  }
  for (size_t i = 0; i < text.size(); ++i)
  {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
    {
      char byte[8];
      std::snprintf(byte, sizeof byte, "0x%02x", c);
      file.fail(std::string("control byte ") + byte + " at line " + lineOf(i) + " (a YAML file is text)");
    }
  }
  try
  {
    YAML::Node root = YAML::Load(text);
    if (documentCount(text) > 1)
      file.fail("holds more than one YAML document (or text yaml-cpp reads as several); the file must be one");
    return root;
  }
  catch (const YAML::DeepRecursion& e)
  {
    file.fail("not valid YAML: nested deeper than " + std::to_string(e.depth() - 1) + " levels (line " +
              std::to_string(e.mark.line + 1) + ")");
  }
  catch (const YAML::Exception& e)
  {
    const std::string line = e.mark.line >= 0 ? " (line " + std::to_string(e.mark.line + 1) + ")" : "";
    file.fail("not valid YAML: " + printable(e.msg) + line);
  }
}

void checkKeys(const YAML::Node& mapping, const std::set<std::string>& allowed, const Where& where)
{
  if (!mapping.IsMap())
    where.fail(std::string("is ") + shapeOf(mapping) + "; a mapping is expected");
  std::set<std::string> seen;
  for (const auto& kv : mapping)
  {
    if (!kv.first.IsScalar())
      where.fail("a key must be a plain name (line " + std::to_string(kv.first.Mark().line + 1) + ")");
    const std::string& key = kv.first.Scalar();
    if (!seen.insert(key).second)
      where.fail("duplicate key " + quoted(key));
    if (!allowed.count(key))
    {
      std::string list;
      for (const std::string& a : allowed)
        list += (list.empty() ? "" : ", ") + a;
      where.fail("unknown key " + quoted(key) + " (allowed: " + list + ")");
    }
  }
}

double number(const YAML::Node& value, const std::string& label, const Where& where)
{
  if (!value)
    where.fail(label + " is missing");
  if (!value.IsScalar())
    where.fail(label + " is " + shapeOf(value) + "; a number is expected");
  const std::string& text = value.Scalar();
  const std::string& tag = value.Tag();
  if (tag == "!" || tag == kStrTag)
    where.fail(label + " is a string, not a number: " + quoted(text) + " (write numbers without quotes)");
  if (tag != "?" && tag != "tag:yaml.org,2002:float" && tag != "tag:yaml.org,2002:int")
    where.fail(label + " has the tag " + quoted(tag) + "; a number is expected");
  if (isInfOrNan(text))
    where.fail(label + " is not finite: " + quoted(text));
  if (!isDecimal(text))
    where.fail(label + " is not a number: " + quoted(text));
  const double v = std::strtod(text.c_str(), nullptr);
  if (!std::isfinite(v))
    where.fail(label + " is not finite: " + quoted(text));
  return v;
}

std::string string(const YAML::Node& value, const std::string& label, const Where& where, size_t max_bytes,
                   bool allow_empty)
{
  const std::string text = stringText(value, label, where, "a string");
  if (text.empty() && !allow_empty)
    where.fail(label + " is empty");
  if (text.size() > max_bytes)
    where.fail(label + " is " + std::to_string(text.size()) + " bytes long; at most " + std::to_string(max_bytes) +
               " are allowed");
  return text;
}

std::string name(const YAML::Node& value, const std::string& label, const Where& where)
{
  const std::string text = stringText(value, label, where, "a name");
  if (!isValidName(text))
    where.fail("bad " + label + " " + quoted(text) + " (allowed characters: A-Z a-z 0-9 _, 1 to " +
               std::to_string(kMaxNameLength) + " of them)");
  return text;
}
}  // namespace yaml
}  // namespace lifelong_nav
