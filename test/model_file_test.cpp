// Model files: round trip, refusal of truncated / corrupted / foreign files, atomic write.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/file_io.h"
#include "lifelong_nav/model_file.h"

using namespace lifelong_nav;

namespace
{
const std::string kDir = std::string(LN_SOURCE_DIR) + "/test/fixtures/dqn/";

std::string tmpPath(const std::string& name)
{
  return "/tmp/ln_model_test_" + std::to_string(::getpid()) + "_" + name;
}

std::string readAll(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeAll(const std::string& path, const std::string& data)
{
  std::ofstream out(path, std::ios::binary);
  out << data;
}

struct Saved
{
  TopoMap map;
  Mlp net;
  ModelInfo info;
  std::string path;
};

Saved saveTiny(const std::string& name)
{
  TopoMap map = TopoMap::load(kDir + "tiny.yaml");
  Mlp net(MlpShape{map.numStates() + map.numGoals(), 16, 4});
  Rng rng(9);
  net.initialize(rng);
  ModelInfo info = makeModelInfo(map, net);
  info.profile = "paper";
  info.seed = 42;
  info.episodes = 123;
  info.env_steps = 4567;
  info.updates = 4500;
  info.test_success_rate = 0.75;
  const std::string path = tmpPath(name);
  saveModel(path, info, net);
  return Saved{map, net, info, path};
}

void expectModelError(const std::string& path, const std::string& fragment)
{
  try
  {
    loadModel(path);
    FAIL() << "loaded a bad model";
  }
  catch (const ModelError& e)
  {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(ModelFile, RoundTrip)
{
  const Saved s = saveTiny("roundtrip");
  const Model m = loadModel(s.path);
  EXPECT_EQ(m.network.params(), s.net.params());
  EXPECT_EQ(m.info.map_name, "tiny");
  EXPECT_EQ(m.info.fingerprint, s.map.fingerprint());
  EXPECT_EQ(m.info.seed, 42u);
  EXPECT_EQ(m.info.episodes, 123);
  EXPECT_EQ(m.info.env_steps, 4567);
  EXPECT_EQ(m.info.shape.hidden, 16);
  EXPECT_DOUBLE_EQ(m.info.test_success_rate, 0.75);
  EXPECT_NO_THROW(checkModelMatchesMap(m.info, s.map, s.path));
  std::remove(s.path.c_str());
}

TEST(ModelFile, RefusesEveryTruncation)
{
  const Saved s = saveTiny("trunc");
  const std::string data = readAll(s.path);
  const std::string cut = tmpPath("cut");
  for (size_t len = 0; len < data.size(); len += (len < 400 ? 1 : 97))
  {
    writeAll(cut, data.substr(0, len));
    EXPECT_THROW(loadModel(cut), ModelError) << "length " << len;
  }
  std::remove(cut.c_str());
  std::remove(s.path.c_str());
}

TEST(ModelFile, RefusesCorruptedBytes)
{
  const Saved s = saveTiny("corrupt");
  std::string data = readAll(s.path);
  const std::string bad = tmpPath("bad");
  std::string flipped = data;
  flipped[flipped.size() - 5] ^= 0x10;  // payload
  writeAll(bad, flipped);
  expectModelError(bad, "checksum");
  flipped = data;
  const size_t pos = flipped.find("seed=42");
  flipped[pos + 5] = '3';  // header value, still parseable
  writeAll(bad, flipped);
  expectModelError(bad, "checksum");
  writeAll(bad, data + "x");
  expectModelError(bad, "trailing");
  writeAll(bad, "LNDQN 9\n" + data.substr(data.find('\n') + 1));
  expectModelError(bad, "version 9");
  writeAll(bad, "hello world\n");
  expectModelError(bad, "not a lifelong_nav model");
  expectModelError(tmpPath("missing"), "cannot open");
  std::remove(bad.c_str());
  std::remove(s.path.c_str());
}

TEST(ModelFile, TheChecksumCoversTheWholeHeader)
{
  const Saved s = saveTiny("header");
  const std::string data = readAll(s.path);
  const std::string bad = tmpPath("header_bad");
  // Lines inserted between checksum= and end were parsed but not checksummed (profile=FORGED was reported).
  std::string forged = data;
  forged.insert(forged.find("\nend\n") + 1, "profile=FORGED\nepisodes=-7\n");
  writeAll(bad, forged);
  expectModelError(bad, "after the checksum");
  // A repeated key before the checksum: refused as such, not silently the last one.
  forged = data;
  forged.insert(forged.find("checksum="), "profile=FORGED\n");
  writeAll(bad, forged);
  expectModelError(bad, "header key 'profile' appears twice");
  std::remove(bad.c_str());
  std::remove(s.path.c_str());
}

TEST(ModelFile, RefusesValuesOutOfRangeEvenWithAValidChecksum)
{
  Saved s = saveTiny("range");
  s.info.episodes = -7;
  saveModel(s.path, s.info, s.net);  // written with a correct checksum over the bad value
  expectModelError(s.path, "bad value '-7' for 'episodes'");
  s.info.episodes = 5;
  s.info.test_success_rate = 3.0;
  saveModel(s.path, s.info, s.net);
  expectModelError(s.path, "test_success_rate");
  std::remove(s.path.c_str());
}

TEST(ModelFile, ReadsOnlyBoundedRegularFiles)
{
  expectModelError("/dev/zero", "is a character device; a model file must be a regular file");
  expectModelError(std::string(LN_SOURCE_DIR) + "/test", "is a directory, not a model file");
  // A (sparse) file one byte over the limit is refused from its size, without reading it.
  const std::string big = tmpPath("big");
  {
    std::ofstream f(big, std::ios::binary);
  }
  ASSERT_EQ(::truncate(big.c_str(), static_cast<off_t>(kMaxModelFileBytes) + 1), 0);
  expectModelError(big, "bytes; a model file may have at most " + std::to_string(kMaxModelFileBytes));
  std::remove(big.c_str());
}

TEST(ModelFile, RefusesAModelForAnotherMapNamingBoth)
{
  const Saved s = saveTiny("foreign");
  const TopoMap other = TopoMap::load(kDir + "other.yaml");
  const Model m = loadModel(s.path);
  try
  {
    checkModelMatchesMap(m.info, other, s.path);
    FAIL() << "accepted a model for another map";
  }
  catch (const ModelError& e)
  {
    const std::string what = e.what();
    EXPECT_NE(what.find("'tiny'"), std::string::npos) << what;
    EXPECT_NE(what.find("'other'"), std::string::npos) << what;
  }
  std::remove(s.path.c_str());
}

TEST(ModelFile, WriteIsAtomicAndFailsCleanly)
{
  const Saved s = saveTiny("atomic");
  const std::string before = readAll(s.path);
  // Overwrite with other weights: the file is either old or new, never a mix, and no temporary remains.
  Mlp net2 = s.net;
  net2.params()[0] += 1.f;
  saveModel(s.path, s.info, net2);
  EXPECT_NE(readAll(s.path), before);
  EXPECT_FALSE(std::ifstream(s.path + ".tmp." + std::to_string(::getpid())).good());
  EXPECT_THROW(saveModel("/nonexistent_dir_ln/x.model", s.info, s.net), ModelError);
  std::remove(s.path.c_str());
}
