/// @file yaml_rules.h
/// How the YAML loaders (the map, TopoMap::load, and the world, sim::loadWorldFile) read a document and its scalars,
/// so both apply one set of rules (docs/map_format.md, "Values"):
///  - the text must be UTF-8; keys are plain names, never duplicated, and only the allowed ones;
///  - a number is an unquoted decimal scalar that reads as a finite double: "0.0" in quotes is a string, not a
///    number, and is refused;
///  - a string is a quoted scalar, or an unquoted one that YAML would not read as a number, a boolean or null
///    (`name: 123` is a number where a name is expected, and is refused); it holds no control character;
///  - null where a value, a list or a mapping is expected is refused.
/// Every refusal throws the loader's own error type with "<file>: <where>: <what>", values shown printable().
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

namespace lifelong_nav
{
namespace yaml
{
/// Throws a loader's error type (MapError, WorldError) with the whole message; never returns.
using Thrower = void (*)(const std::string& message);

template <typename Error>
[[noreturn]] void throwAs(const std::string& message)
{
  throw Error(message);
}

/// A place in a file for messages: "<file>" or "<file>: walls[3]" or "<file>: node 'D1'".
class Where
{
public:
  Where(std::string prefix, Thrower thrower) : prefix_(std::move(prefix)), thrower_(thrower)
  {}
  /// Throws "<prefix>: <what>" as the loader's error type.
  [[noreturn]] void fail(const std::string& what) const;
  /// A place inside this one.
  Where operator/(const std::string& inner) const
  {
    return Where(prefix_ + ": " + inner, thrower_);
  }
  const std::string& prefix() const
  {
    return prefix_;
  }

private:
  std::string prefix_;
  Thrower thrower_;
};

/// Parses one YAML document. Refuses text that is not UTF-8 or holds control bytes (naming the line and byte), YAML
/// syntax errors (naming the line), nesting deeper than yaml-cpp's guard and a second document. Returns a null node
/// for an empty document.
YAML::Node parseDocument(const std::string& text, const Where& file);

/// Checks a mapping's keys: each a scalar, none twice, all in `allowed`. `where` names the mapping.
void checkKeys(const YAML::Node& mapping, const std::set<std::string>& allowed, const Where& where);

/// A finite number: an unquoted scalar that reads whole as a decimal number. `label` names it ("'x'",
/// "coordinate 'x'"). Refuses null, lists, quoted text, words and non-finite values (.inf, .nan, 1e999).
double number(const YAML::Node& value, const std::string& label, const Where& where);

/// A string: quoted, or unquoted and not a YAML number, boolean or null; no control characters; at most
/// `max_bytes` bytes; non-empty unless `allow_empty`.
std::string string(const YAML::Node& value, const std::string& label, const Where& where, size_t max_bytes,
                   bool allow_empty = false);

/// A name of the rule in text.h (isValidName: [A-Za-z0-9_], 1 to 255 characters), read as string() reads.
std::string name(const YAML::Node& value, const std::string& label, const Where& where);

/// Whether an unquoted scalar's text reads, in YAML's core schema, as null, a boolean, an integer or a float.
bool plainIsNonString(const std::string& text);
}  // namespace yaml
}  // namespace lifelong_nav
