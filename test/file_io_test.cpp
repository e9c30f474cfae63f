// file_io.h, text.h, yaml_rules.h: bounded reads of regular files only, outputs that never replace an input or a
// device and appear only when complete, the name rule, printable messages and the YAML value rules.
#include <gtest/gtest.h>

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/file_io.h"
#include "lifelong_nav/text.h"
#include "lifelong_nav/yaml_rules.h"

using namespace lifelong_nav;

namespace
{
/// A fresh folder under /tmp, removed with its files at the end of the test.
class TempDir
{
public:
  TempDir()
  {
    char tmpl[] = "/tmp/ln_file_io_test_XXXXXX";
    path_ = ::mkdtemp(tmpl);
  }
  ~TempDir()
  {
    for (const std::string& f : files())
      std::remove((path_ + "/" + f).c_str());
    ::rmdir(path_.c_str());
  }
  std::string operator/(const std::string& name) const
  {
    return path_ + "/" + name;
  }
  const std::string& path() const
  {
    return path_;
  }
  std::vector<std::string> files() const
  {
    std::vector<std::string> out;
    if (DIR* d = ::opendir(path_.c_str()))
    {
      while (dirent* e = ::readdir(d))
        if (std::string(e->d_name) != "." && std::string(e->d_name) != "..")
          out.push_back(e->d_name);
      ::closedir(d);
    }
    return out;
  }

private:
  std::string path_;
};

void writeText(const std::string& path, const std::string& text)
{
  std::ofstream(path, std::ios::binary) << text;
}

std::string readText(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string readProblem(const std::string& path, size_t max_bytes = 1000)
{
  std::string contents, problem;
  if (tryReadInputFile(path, "map file", max_bytes, contents, problem))
    return "";
  return problem;
}

std::string outputProblem(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs)
{
  try
  {
    checkOutputPaths(outputs, inputs);
  }
  catch (const FileError& e)
  {
    return e.what();
  }
  return "";
}

bool contains(const std::string& haystack, const std::string& needle)
{
  return haystack.find(needle) != std::string::npos;
}
}  // namespace

TEST(ReadInputFile, ReadsARegularFileWhole)
{
  TempDir dir;
  writeText(dir / "a.yaml", std::string("x\0y", 3));
  EXPECT_EQ(readInputFile<MapError>(dir / "a.yaml", "map file", 3), std::string("x\0y", 3));
  EXPECT_THROW(readInputFile<MapError>(dir / "a.yaml", "map file", 2), MapError);
}

TEST(ReadInputFile, RefusesWhatIsNotARegularFileWithoutBlockingOrReading)
{
  TempDir dir;
  ASSERT_EQ(::mkfifo((dir / "fifo.yaml").c_str(), 0600), 0);  // opening it for reading would block
  EXPECT_TRUE(contains(readProblem(dir / "fifo.yaml"), "fifo.yaml: is a FIFO; a map file must be a regular file"))
      << readProblem(dir / "fifo.yaml");
  EXPECT_TRUE(contains(readProblem(dir.path()), ": is a directory, not a map file")) << readProblem(dir.path());
  EXPECT_TRUE(contains(readProblem("/dev/zero"), "/dev/zero: is a character device")) << readProblem("/dev/zero");
  EXPECT_TRUE(contains(readProblem("/dev/null"), "/dev/null: is a character device"));
  EXPECT_TRUE(contains(readProblem(dir / "missing.yaml"), "missing.yaml: cannot open map file (No such file"));
  EXPECT_TRUE(contains(readProblem(""), "cannot open map file"));
  writeText(dir / "big.yaml", std::string(1001, 'x'));
  EXPECT_TRUE(contains(readProblem(dir / "big.yaml"), "big.yaml: is 1001 bytes; a map file may have at most 1000"))
      << readProblem(dir / "big.yaml");
  // A control character in the path is shown escaped, never cutting the message.
  EXPECT_TRUE(contains(readProblem(dir / "a\nb\x01.yaml"), "a\\x0ab\\x01.yaml: cannot open"))
      << readProblem(dir / "a\nb\x01.yaml");
}

TEST(CheckOutputPaths, AnOutputMustNotBeAnInputInAnySpelling)
{
  TempDir dir;
  writeText(dir / "map.yaml", "name: m\n");
  ASSERT_EQ(::symlink((dir / "map.yaml").c_str(), (dir / "link.yaml").c_str()), 0);
  ASSERT_EQ(::link((dir / "map.yaml").c_str(), (dir / "hard.yaml").c_str()), 0);
  const std::vector<NamedPath> inputs = {{"--map", dir / "map.yaml"}};
  for (const std::string& out : {dir / "map.yaml", dir.path() + "/./map.yaml", dir / "link.yaml", dir / "hard.yaml"})
  {
    const std::string msg = outputProblem({{"--out", out}}, inputs);
    EXPECT_TRUE(contains(msg, "is the same file as --map")) << out << ": " << msg;
  }
  EXPECT_EQ(outputProblem({{"--out", dir / "new.model"}, {"--log", dir / "log.csv"}}, inputs), "");
  // Two outputs naming one absent file through different spellings.
  EXPECT_TRUE(contains(outputProblem({{"--out", dir / "x"}, {"--log", dir.path() + "/./x"}}, inputs),
                       "is the same file as --out"));
  // An input that does not exist is its loader's to report.
  EXPECT_EQ(outputProblem({{"--out", dir / "new.model"}}, {{"--map", dir / "nope.yaml"}}), "");
}

TEST(CheckOutputPaths, AnOutputMustBeARegularFileOrAbsentInAnExistingFolder)
{
  TempDir dir;
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  EXPECT_TRUE(contains(outputProblem({{"--out", "/dev/null"}}, {}), "--out /dev/null: is a character device"));
  EXPECT_TRUE(contains(outputProblem({{"--log", "/dev/full"}}, {}), "is a character device"));
  EXPECT_TRUE(contains(outputProblem({{"--out", dir / "fifo"}}, {}), "is a FIFO"));
  EXPECT_TRUE(contains(outputProblem({{"--out", dir.path()}}, {}), "is a directory"));
  EXPECT_TRUE(contains(outputProblem({{"--out", dir.path() + "/"}}, {}), "names a folder"));
  EXPECT_TRUE(contains(outputProblem({{"--out", dir / "no/such/x.model"}}, {}), "does not exist"));
  EXPECT_TRUE(contains(outputProblem({{"--out", ""}}, {}), "--out: empty path"));
}

TEST(AtomicFile, TheTargetChangesOnlyOnCommit)
{
  TempDir dir;
  const std::string target = dir / "out.csv";
  writeText(target, "old");
  {
    AtomicFile f(target, "--log");
    f.write("new contents");
    f.finish();
    EXPECT_EQ(readText(target), "old");
  }  // not committed: the temporary goes, the target stays
  EXPECT_EQ(readText(target), "old");
  EXPECT_EQ(dir.files(), std::vector<std::string>{"out.csv"});
  {
    AtomicFile a(target, "--log"), b(dir / "model", "--out");
    a.write("new");
    b.write("model");
    commitAll({&a, &b});
  }
  EXPECT_EQ(readText(target), "new");
  EXPECT_EQ(readText(dir / "model"), "model");
  EXPECT_EQ(dir.files().size(), 2u);
  writeFileAtomically(target, "again", "--log");
  EXPECT_EQ(readText(target), "again");
}

TEST(AtomicFile, NeverReplacesWhatBecameADevice)
{
  TempDir dir;
  const std::string target = dir / "out";
  AtomicFile f(target, "--out");
  f.write("x");
  ASSERT_EQ(::mkfifo(target.c_str(), 0600), 0);  // appears between the checks and the rename
  try
  {
    f.commit();
    FAIL() << "renamed over a FIFO";
  }
  catch (const FileError& e)
  {
    EXPECT_TRUE(contains(e.what(), "it is a FIFO now")) << e.what();
  }
  struct stat st;
  ASSERT_EQ(::lstat(target.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST(AtomicFile, AWriteErrorThrowsAndLeavesNothing)
{
  TempDir dir;
  const std::string target = dir / "log.csv";
  // In a child: a 4 KiB file-size limit makes write() fail with EFBIG (SIGXFSZ ignored, as the tools do).
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0)
  {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    try
    {
      AtomicFile f(target, "--log");
      f.write(std::string(3 << 20, 'x'));
      f.commit();
    }
    catch (const FileError& e)
    {
      ::_exit(contains(e.what(), "cannot write --log") && contains(e.what(), "File too large") ? 0 : 3);
    }
    ::_exit(4);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "3: wrong message, 4: no error";
  EXPECT_TRUE(dir.files().empty());
}

TEST(Text, NamesFollowTheRuleAtAnyLength)
{
  EXPECT_TRUE(isValidName("D1"));
  EXPECT_TRUE(isValidName("a_B_9"));
  EXPECT_TRUE(isValidName(std::string(kMaxNameLength, 'x')));
  EXPECT_FALSE(isValidName(std::string(kMaxNameLength + 1, 'x')));
  EXPECT_FALSE(isValidName(std::string(10000000, 'x')));
  EXPECT_FALSE(isValidName(""));
  EXPECT_FALSE(isValidName("Room 1"));
  EXPECT_FALSE(isValidName(std::string("D\0", 2)));
  EXPECT_FALSE(isValidName("caf\xc3\xa9"));
}

TEST(Text, PrintableEscapesWhatWouldCutOrCorruptAMessage)
{
  EXPECT_EQ(printable(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(printable("tab\there\n"), "tab\\x09here\\x0a");
  EXPECT_EQ(printable("caf\xc3\xa9"), "caf\xc3\xa9");       // valid UTF-8 stays
  EXPECT_EQ(printable("caf\xe9"), "caf\\xe9");              // Latin-1 byte
  EXPECT_EQ(printable("\xc0\x80"), "\\xc0\\x80");           // overlong NUL
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // surrogate
  EXPECT_EQ(printable(std::string(300, 'a'), 10), "aaaaaaaaaa... (300 bytes)");
  EXPECT_EQ(quoted("x"), "'x'");
  EXPECT_EQ(firstInvalidUtf8("ok \xe2\x82\xac"), std::string::npos);
  EXPECT_EQ(firstInvalidUtf8("ok \xf4\x90\x80\x80"), 3u);  // above U+10FFFF
  EXPECT_EQ(firstInvalidUtf8("ok \xe2\x82"), 3u);          // truncated
}

TEST(YamlRules, PlainScalarsThatAreNotStrings)
{
  for (const char* s : {"", "~", "null", "NULL", "true", "False", "123", "-7", "+1", "0x1F", "0o17", "1.5", ".5", "1e3",
                        "-1.5E-3", ".inf", "-.Inf", ".nan"})
    EXPECT_TRUE(yaml::plainIsNonString(s)) << s;
  for (const char* s : {"D1", "Home", "0x", "1e", "e3", "1.2.3", "inf", "nan", "yes", "on", "1_000", "12ab"})
    EXPECT_FALSE(yaml::plainIsNonString(s)) << s;
}

TEST(YamlRules, NumbersAreUnquotedFiniteDecimals)
{
  const yaml::Where where("f.yaml", &yaml::throwAs<MapError>);
  const auto value = [](const std::string& doc) { return YAML::Load("v: " + doc)["v"]; };
  EXPECT_DOUBLE_EQ(yaml::number(value("1.5"), "'v'", where), 1.5);
  EXPECT_DOUBLE_EQ(yaml::number(value("-2e-3"), "'v'", where), -2e-3);
  EXPECT_DOUBLE_EQ(yaml::number(value("!!float 3"), "'v'", where), 3.0);
  const auto error = [&](const std::string& doc) {
    try
    {
      yaml::number(value(doc), "'v'", where);
    }
    catch (const MapError& e)
    {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("'1.5'"), "f.yaml: 'v' is a string, not a number: '1.5' (write numbers without quotes)");
  EXPECT_EQ(error("1e999"), "f.yaml: 'v' is not finite: '1e999'");
  EXPECT_EQ(error(".nan"), "f.yaml: 'v' is not finite: '.nan'");
  EXPECT_EQ(error("east"), "f.yaml: 'v' is not a number: 'east'");
  EXPECT_EQ(error("0x10"), "f.yaml: 'v' is not a number: '0x10'");
  EXPECT_EQ(error("null"), "f.yaml: 'v' is null; a number is expected");
  EXPECT_EQ(error("[1]"), "f.yaml: 'v' is a list; a number is expected");
}

TEST(MakeDirectories, CreatesMissingParentsAndRefusesAFileInTheWay)
{
  TempDir dir;
  EXPECT_TRUE(makeDirectories(dir / "a/b/c"));
  struct stat st;
  EXPECT_TRUE(::stat((dir / "a/b/c").c_str(), &st) == 0 && S_ISDIR(st.st_mode));
  EXPECT_TRUE(makeDirectories(dir / "a/b/c"));  // already there
  EXPECT_TRUE(makeDirectories(dir / "a/b/"));   // a trailing slash
  {
    std::ofstream f(dir / "file");
  }
  EXPECT_FALSE(makeDirectories(dir / "file"));
  EXPECT_FALSE(makeDirectories(dir / "file/sub"));
  EXPECT_FALSE(makeDirectories(""));
  ::rmdir((dir / "a/b/c").c_str());
  ::rmdir((dir / "a/b").c_str());
  ::rmdir((dir / "a").c_str());
}
