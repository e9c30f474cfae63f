// Bounded input reads and atomic outputs (include/lifelong_nav/file_io.h, docs/cli.md "Files").
#include "lifelong_nav/file_io.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lifelong_nav/text.h"

namespace lifelong_nav
{
namespace
{
std::string shown(const std::string& path)
{
  return printable(path, PATH_MAX);
}

/// What a non-regular file is, for messages.
const char* fileKind(mode_t mode)
{
  if (S_ISDIR(mode))
    return "a directory";
  if (S_ISFIFO(mode))
    return "a FIFO";
  if (S_ISCHR(mode))
    return "a character device";
  if (S_ISBLK(mode))
    return "a block device";
  if (S_ISSOCK(mode))
    return "a socket";
  if (S_ISLNK(mode))
    return "a symbolic link";
  return "not a regular file";
}

std::string folderOf(const std::string& path)
{
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos)
    return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string baseOf(const std::string& path)
{
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

/// Identity of a path for "is it the same file": device and inode when it exists, else the canonical folder plus
/// the base name (two spellings of one absent file agree).
struct FileIdentity
{
  bool exists = false;
  dev_t dev = 0;
  ino_t ino = 0;
  std::string canonical;

  bool operator==(const FileIdentity& o) const
  {
    if (exists && o.exists)
      return dev == o.dev && ino == o.ino;
    return !exists && !o.exists && !canonical.empty() && canonical == o.canonical;
  }
};

FileIdentity identityOf(const std::string& path)
{
  FileIdentity id;
  struct stat st;
  if (::stat(path.c_str(), &st) == 0)
  {
    id.exists = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    return id;
  }
  char buf[PATH_MAX];
  if (::realpath(folderOf(path).c_str(), buf))
    id.canonical = std::string(buf) + "/" + baseOf(path);
  return id;
}

ssize_t readSome(int fd, char* buf, size_t n)
{
  for (;;)
  {
    const ssize_t got = ::read(fd, buf, n);
    if (got >= 0 || errno != EINTR)
      return got;
  }
}
}  // namespace

bool tryReadInputFile(const std::string& path, const char* what, size_t max_bytes, std::string& contents,
                      std::string& problem)
{
  const std::string p = shown(path);
  const auto refuse = [&](const std::string& why) {
    problem = p + ": " + why;
    return false;
  };
  // stat() before open(): opening a FIFO blocks and opening some devices has effects (a tape rewinds).
  struct stat st;
  if (path.empty() || ::stat(path.c_str(), &st) != 0)
    return refuse(std::string("cannot open ") + what + " (" + std::strerror(path.empty() ? ENOENT : errno) + ")");
  if (S_ISDIR(st.st_mode))
    return refuse(std::string("is a directory, not a ") + what);
  if (!S_ISREG(st.st_mode))
    return refuse(std::string("is ") + fileKind(st.st_mode) + "; a " + what + " must be a regular file");
  if (static_cast<unsigned long long>(st.st_size) > max_bytes)
    return refuse(std::string("is ") + std::to_string(st.st_size) + " bytes; a " + what + " may have at most " +
                  std::to_string(max_bytes));
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0)
    return refuse(std::string("cannot open ") + what + " (" + std::strerror(errno) + ")");
  struct stat fst;
  if (::fstat(fd, &fst) != 0 || !S_ISREG(fst.st_mode) || fst.st_dev != st.st_dev || fst.st_ino != st.st_ino)
  {
    ::close(fd);
    return refuse(std::string("changed while it was opened; a ") + what + " must be a regular file");
  }
  contents.clear();
  contents.reserve(static_cast<size_t>(fst.st_size));
  char buf[65536];
  for (;;)
  {
    const size_t want = std::min(sizeof buf, max_bytes + 1 - contents.size());
    const ssize_t got = readSome(fd, buf, want);
    if (got < 0)
    {
      const int err = errno;
      ::close(fd);
      return refuse(std::string("cannot read ") + what + " (" + std::strerror(err) + ")");
    }
    if (got == 0)
      break;
    contents.append(buf, static_cast<size_t>(got));
    if (contents.size() > max_bytes)
    {
      ::close(fd);
      contents.clear();
      return refuse(std::string("grew beyond ") + std::to_string(max_bytes) + " bytes while it was read; a " + what +
                    " may have at most " + std::to_string(max_bytes));
    }
  }
  ::close(fd);
  return true;
}

void checkOutputPaths(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs)
{
  std::vector<FileIdentity> seen;
  for (const NamedPath& out : outputs)
  {
    const std::string who = out.label + " " + shown(out.path);
    const auto refuse = [&](const std::string& why) { throw FileError(who + ": " + why); };
    if (out.path.empty())
      throw FileError(out.label + ": empty path");
    if (out.path.back() == '/')
      refuse("names a folder, not a file");
    struct stat st;
    if (::stat(out.path.c_str(), &st) == 0)
    {
      if (S_ISDIR(st.st_mode))
        refuse("is a directory; an output must be a regular file or absent");
      if (!S_ISREG(st.st_mode))
        refuse(std::string("is ") + fileKind(st.st_mode) + "; an output must be a regular file or absent");
    }
    else if (errno != ENOENT)
      refuse(std::string("cannot be written (") + std::strerror(errno) + ")");
    const std::string folder = folderOf(out.path);
    struct stat dst;
    if (::stat(folder.c_str(), &dst) != 0 || !S_ISDIR(dst.st_mode))
      refuse("folder " + shown(folder) + " does not exist");
    if (::access(folder.c_str(), W_OK | X_OK) != 0)
      refuse("folder " + shown(folder) + " is not writable (" + std::strerror(errno) + ")");
    const FileIdentity id = identityOf(out.path);
    for (const NamedPath& in : inputs)
    {
      if (in.path.empty())
        continue;
      const FileIdentity iid = identityOf(in.path);
      if (iid.exists && id == iid)
        refuse("is the same file as " + in.label + " " + shown(in.path) + "; an output must not replace an input");
    }
    for (size_t k = 0; k < seen.size(); ++k)
      if (id == seen[k])
        refuse("is the same file as " + outputs[k].label + " " + shown(outputs[k].path) +
               "; every output needs its own file");
    seen.push_back(id);
  }
}

AtomicFile::AtomicFile(const std::string& path, const std::string& label) : path_(path), label_(label)
{
  if (path_.empty() || path_.back() == '/')
    throw FileError("cannot write " + label_ + " " + shown(path_) + ": not a file name");
  // A fresh name (O_EXCL), so a stale temporary, a link or a FIFO planted under that name is never written through.
  const std::string stem = folderOf(path_) + "/." + baseOf(path_).substr(0, 200) + ".tmp." + std::to_string(::getpid());
  for (int k = 0; fd_ < 0; ++k)
  {
    tmp_ = stem + "." + std::to_string(k);
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOCTTY, 0666);
    if (fd_ < 0 && (errno != EEXIST || k >= 1000))
    {
      const int err = errno;
      tmp_.clear();
      fail("", err);
    }
  }
}

AtomicFile::~AtomicFile()
{
  if (fd_ >= 0)
    ::close(fd_);
  if (!committed_ && !tmp_.empty())
    ::unlink(tmp_.c_str());
}

void AtomicFile::fail(const std::string& what, int err)
{
  throw FileError("cannot write " + label_ + " " + shown(path_) + ": " + (what.empty() ? "" : what + ": ") +
                  std::strerror(err));
}

void AtomicFile::flushBuffer()
{
  size_t done = 0;
  while (done < buffer_.size())
  {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      fail("", n < 0 ? errno : EIO);
    done += static_cast<size_t>(n);
  }
  buffer_.clear();
}

void AtomicFile::write(const char* data, size_t size)
{
  if (fd_ < 0)
    throw FileError("cannot write " + label_ + " " + shown(path_) + ": already finished");
  buffer_.append(data, size);
  if (buffer_.size() >= (size_t(1) << 20))
    flushBuffer();
}

void AtomicFile::finish()
{
  if (fd_ < 0)
    return;
  flushBuffer();
  if (::fsync(fd_) != 0)
    fail("", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0)
    fail("", errno);
}

void AtomicFile::commit()
{
  if (committed_)
    return;
  finish();
  // rename() would replace whatever the target is now; only a regular file (or a link, which rename replaces
  // itself) may be.
  struct stat st;
  if (::lstat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISLNK(st.st_mode))
    throw FileError("cannot write " + label_ + " " + shown(path_) + ": it is " + fileKind(st.st_mode) +
                    " now; an output must be a regular file or absent");
  if (::rename(tmp_.c_str(), path_.c_str()) != 0)
    fail("", errno);
  committed_ = true;
  const int dir = ::open(folderOf(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0)
  {
    ::fsync(dir);  // durability of the rename; the data is already on disk
    ::close(dir);
  }
}

void commitAll(const std::vector<AtomicFile*>& files)
{
  for (AtomicFile* f : files)
    if (f)
      f->finish();
  for (AtomicFile* f : files)
    if (f)
      f->commit();
}

void writeFileAtomically(const std::string& path, const std::string& contents, const std::string& label)
{
  AtomicFile f(path, label);
  f.write(contents);
  f.commit();
}

bool makeDirectories(const std::string& path)
{
  for (size_t i = 1; i <= path.size(); ++i)
    if (i == path.size() || path[i] == '/')
      if (::mkdir(path.substr(0, i).c_str(), 0755) != 0 && errno != EEXIST)
        return false;
  struct stat st;
  return !path.empty() && ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}
}  // namespace lifelong_nav
