/// @file file_io.h
/// Every file the core and the tools read or write goes through here (docs/cli.md, "Files"):
///  - inputs are read whole, only when they are regular files, and never beyond a size limit, so a folder, FIFO,
///    device (/dev/zero) or oversized file is refused with a message instead of blocking or exhausting memory;
///  - outputs are checked before any work (not an input, not another output, a regular file or absent, in an
///    existing folder), written to a temporary next to the target and renamed over it only once complete, so a
///    run that fails leaves every target as it was; write errors throw.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "lifelong_nav/exceptions.h"

namespace lifelong_nav
{
/// Size limits of the loaders, bytes.
constexpr size_t kMaxMapFileBytes = size_t(16) << 20;
constexpr size_t kMaxWorldFileBytes = size_t(16) << 20;
constexpr size_t kMaxModelFileBytes = size_t(1) << 30;

/// Reads the whole of `path` into `contents`. Refuses, without opening it, anything but a regular file (a folder
/// says "is a directory"), and a file larger than `max_bytes`; reads at most max_bytes + 1 bytes even if the
/// file grows. `what` names the kind of file in messages ("map file"). Returns false with `problem` set to
/// "<path>: <why>" (the path shown printable()).
bool tryReadInputFile(const std::string& path, const char* what, size_t max_bytes, std::string& contents,
                      std::string& problem);

/// tryReadInputFile() that throws `Error` (MapError, WorldError, ModelError, ...) with the problem.
template <typename Error>
std::string readInputFile(const std::string& path, const char* what, size_t max_bytes)
{
  std::string contents, problem;
  if (!tryReadInputFile(path, what, max_bytes, contents, problem))
    throw Error(problem);
  return contents;
}

/// A file a tool reads or writes, with the option (or role) that names it in messages, e.g. {"--map", path}.
struct NamedPath
{
  std::string label;
  std::string path;
};

/// Checks outputs before any work is done. Each output must not be the same file as any input or another output
/// (through any spelling, symbolic or hard link), must be a regular file or absent, must not name a folder, and
/// its folder must exist and be writable. Inputs that do not exist are skipped (their loader reports them).
/// Throws FileError naming the output's label and path, and the input it collides with.
void checkOutputPaths(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs);

/// A file written atomically: the bytes go to a new temporary in the target's folder, which replaces the target
/// by rename() only in commit(). Destroying an uncommitted AtomicFile removes the temporary; the target is then
/// untouched. Every I/O failure throws FileError naming the label and the path.
class AtomicFile
{
public:
  /// Creates the temporary now, so an unwritable folder fails before the work that produces the contents.
  AtomicFile(const std::string& path, const std::string& label);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const char* data, size_t size);
  void write(const std::string& text)
  {
    write(text.data(), text.size());
  }
  /// Writes what is buffered, fsyncs and closes the temporary (idempotent).
  void finish();
  /// finish(), then renames the temporary over the target. Refuses when the target has meanwhile become
  /// something other than a regular file (a device must never be replaced).
  void commit();

  const std::string& path() const
  {
    return path_;
  }
  const std::string& label() const
  {
    return label_;
  }

private:
  [[noreturn]] void fail(const std::string& what, int err);
  void flushBuffer();

  std::string path_, label_, tmp_;
  int fd_ = -1;
  std::string buffer_;
  bool committed_ = false;
};

/// Finishes every file first, then commits them in order, so no target is replaced unless all were written.
void commitAll(const std::vector<AtomicFile*>& files);

/// Writes `contents` to `path` atomically (an AtomicFile committed at once); throws FileError.
void writeFileAtomically(const std::string& path, const std::string& contents, const std::string& label);

/// Creates `path` and its missing parents (mode 0755), as `mkdir -p`. True when `path` is a directory afterwards.
bool makeDirectories(const std::string& path);
}  // namespace lifelong_nav
