/// @file text.h
/// Rules for untrusted text, in one place: the name rule of docs/map_format.md and docs/world_format.md, and how
/// names, paths and values read from files or the command line are shown in messages.
#pragma once

#include <cstddef>
#include <string>

namespace lifelong_nav
{
/// Longest node, obstacle or map name, in bytes (docs/map_format.md).
constexpr size_t kMaxNameLength = 255;

/// Whether `name` is a name of docs/map_format.md: 1 to kMaxNameLength characters from [A-Za-z0-9_]. A plain loop,
/// so any length of input costs one pass and no recursion.
bool isValidName(const std::string& name);

/// `text` as it may appear in a message or a JSON string: NUL, control bytes, DEL and bytes that are not valid
/// UTF-8 become \xNN escapes (so a message is never cut and its JSON is valid UTF-8); valid UTF-8 is kept. Text
/// longer than `max_bytes` is cut there and says how long it was.
std::string printable(const std::string& text, size_t max_bytes = 120);

/// `printable(text)` in single quotes, the way messages quote a name, key or value.
std::string quoted(const std::string& text, size_t max_bytes = 120);

/// Byte offset of the first byte of `text` that is not part of valid UTF-8 (overlong forms, surrogates and code
/// points above U+10FFFF are invalid), or std::string::npos when all of it is valid.
size_t firstInvalidUtf8(const std::string& text);

/// Whether `text` holds a control character (bytes 0x00-0x1f or 0x7f; tab included).
bool hasControlCharacter(const std::string& text);

/// `value` with `digits` digits after the point ("10.00", "0.21"), for messages; "nan"/"inf" as printf writes them.
std::string fixedDecimal(double value, int digits);
}  // namespace lifelong_nav
