// The recipes of config/profiles/ and resolveConfig() over them (profiles.h, docs/profiles.md).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "lifelong_nav/exceptions.h"
#include "lifelong_nav/profiles.h"

using namespace lifelong_nav;

namespace
{
const std::string kMaps = std::string(LN_SOURCE_DIR) + "/maps/";

// A comb of n waypoints, each with a destination on its left: 2n + 1 nodes + U.
TopoMap comb(int n)
{
  std::string yaml = "name: comb\nframe_id: map\nnodes:\n  - {name: Home, kind: home, x: 0, y: 0}\n";
  std::string parent = "Home";
  for (int i = 1; i <= n; ++i)
  {
    const std::string v = "V" + std::to_string(i), x = std::to_string(i);
    yaml += "  - {name: " + v + ", kind: waypoint, x: " + x + ", y: 0, parent: " + parent + ", branch: forward}\n";
    yaml += "  - {name: D" + x + ", kind: destination, x: " + x + ", y: 1, parent: " + v + ", branch: left}\n";
    parent = v;
  }
  return TopoMap::fromYaml(yaml, "comb");
}

// A recipe file in a fresh folder; removed with it.
class RecipeDir
{
public:
  RecipeDir()
  {
    char tmpl[] = "/tmp/ln_recipes_XXXXXX";
    dir_ = mkdtemp(tmpl);
  }
  ~RecipeDir()
  {
    for (const std::string& f : files_)
      std::remove(f.c_str());
    rmdir(dir_.c_str());
  }
  std::string write(const std::string& name, const std::string& text)
  {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    files_.push_back(path);
    return path;
  }

private:
  std::string dir_;
  std::vector<std::string> files_;
};

std::string refusal(const std::string& profile, const TopoMap& map, const ConfigOverrides& o = {})
{
  try
  {
    resolveConfig(profile, map, o);
  }
  catch (const ArgumentError& e)
  {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Recipes, PaperIsTheTablesOfThePaper)
{
  const TopoMap maze = TopoMap::load(kMaps + "maze.yaml");
  const DqnConfig c = resolveConfig("paper", maze);
  EXPECT_EQ(c.profile, "paper");
  EXPECT_EQ(c.hidden, 190);
  EXPECT_EQ(c.episodes, 56000);
  EXPECT_EQ(c.gamma, 0.95);
  EXPECT_EQ(c.adam.learning_rate, 0.001);
  EXPECT_EQ(c.batch_size, 32);
  EXPECT_EQ(c.replay_capacity, 50000u);
  EXPECT_EQ(c.learning_starts, 32);
  EXPECT_EQ(c.eval_every, 100);
  EXPECT_TRUE(c.exploration.empty());
  EXPECT_EQ(recipeNote(c), "");
  EXPECT_EQ(recipeFile("paper").substr(recipeFile("paper").size() - 27), "/config/profiles/paper.yaml");
}

TEST(Recipes, FastNamesItsFormulasAndKeepsItsRecipeBelowTwoHundredStates)
{
  const TopoMap maze = TopoMap::load(kMaps + "maze.yaml");
  const DqnConfig c = resolveConfig("fast", maze);
  EXPECT_EQ(c.profile, "fast");
  EXPECT_EQ(c.episodes, 14000);                // 56000 / 4
  EXPECT_EQ(c.epsilon_decay_episodes, 1400);   // a tenth of it
  EXPECT_EQ(c.eval_every, 108);                // |S|
  EXPECT_EQ(c.replay_capacity, 200000u);       // 64 · 108 · 19 is less
  EXPECT_EQ(c.learning_starts, 256);
  EXPECT_EQ(c.her_goals, -1);
  EXPECT_TRUE(c.explores("explore_safe") && c.sparse_adam && c.stop_when_optimal);
  EXPECT_EQ(recipeNote(c), "profile fast: recipe fast (108 states; fewer than 200)");
  EXPECT_EQ(describeConfig(c).find("recipe"), std::string::npos) << "small maps are described as before recipes";
}

TEST(Recipes, FastPicksFastLargeOnLargeMapsAndSaysWhy)
{
  const TopoMap large = comb(100);  // 202 states
  const DqnConfig c = resolveConfig("fast", large);
  EXPECT_EQ(c.profile, "fast");
  EXPECT_EQ(c.recipe, "fast_large");
  EXPECT_EQ(recipeNote(c), "profile fast: recipe fast_large (202 states; at least 200)");
  const std::string d = describeConfig(c);
  const std::string tail = ",recipe:fast_large (202 states; at least 200)";
  ASSERT_GT(d.size(), tail.size());
  EXPECT_EQ(d.substr(d.size() - tail.size()), tail) << d;
  EXPECT_NE(d.find(",explore_unreached:1,break_loops:1,recipe:"), std::string::npos) << d;
  EXPECT_EQ(c.hidden, 256);
  EXPECT_EQ(c.episodes, 30000);
  EXPECT_TRUE(c.return_bound && c.bound_shortcuts && c.markov_rewards);
  // Asked for by name, fast_large is its own recipe; a smaller comb keeps fast.
  EXPECT_EQ(recipeNote(resolveConfig("fast_large", large)), "");
  EXPECT_EQ(resolveConfig("fast", comb(98)).recipe, "fast");
  EXPECT_FALSE(resolveConfig("fast", comb(98)).return_bound);
}

TEST(Recipes, AUsersFileBuildsOnAShippedRecipe)
{
  RecipeDir dir;
  const std::string file = dir.write("mine.yaml",
                                     "name: mine\nbase: fast\nbatch: 16\n"
                                     "episodes: {of: states, times: 10}\nepsilon-episodes: {of: episodes, divide: 2}\n");
  const TopoMap house = TopoMap::load(kMaps + "house.yaml");
  const DqnConfig c = resolveConfig(file, house);
  EXPECT_EQ(c.profile, "mine");
  EXPECT_EQ(c.batch_size, 16);
  EXPECT_EQ(c.episodes, 150);
  EXPECT_EQ(c.epsilon_decay_episodes, 75) << "keys apply in the order written";
  EXPECT_EQ(c.her_goals, -1) << "from its base";
  EXPECT_EQ(c.recipe, file + " with fast");
  EXPECT_NE(describeConfig(c).find(",recipe:" + file + " with fast (15 states; fewer than 200)"), std::string::npos);
  // Overrides still come last.
  EXPECT_EQ(resolveConfig(file, house, { { "batch", "8" } }).batch_size, 8);
  // A base given as a path is relative to the file that names it.
  const std::string child = dir.write("child.yaml", "name: child\nbase: mine.yaml\nbatch: 4\n");
  EXPECT_EQ(resolveConfig(child, house).episodes, 150);
}

TEST(Recipes, BadRecipesAreRefusedNamingTheFileAndTheKey)
{
  RecipeDir dir;
  const TopoMap house = TopoMap::load(kMaps + "house.yaml");
  const std::string unknown = dir.write("unknown.yaml", "name: u\nbase: paper\nturbo: 1\n");
  EXPECT_NE(refusal(unknown, house).find(unknown + ": unknown key 'turbo'"), std::string::npos) << refusal(unknown, house);
  const std::string bad = dir.write("bad.yaml", "name: b\nbase: paper\nexplore-safe: true\n");
  EXPECT_NE(refusal(bad, house).find("--explore-safe"), std::string::npos) << refusal(bad, house);
  EXPECT_NE(refusal(bad, house).find(bad), std::string::npos);
  const std::string formula = dir.write("formula.yaml", "name: f\nbase: paper\nhidden: {of: width}\n");
  EXPECT_NE(refusal(formula, house).find("unknown quantity 'width'"), std::string::npos) << refusal(formula, house);
  const std::string a = dir.write("a.yaml", "name: a\nbase: b.yaml\n");
  dir.write("b.yaml", "name: b\nbase: a.yaml\n");
  EXPECT_NE(refusal(a, house).find("cycle"), std::string::npos) << refusal(a, house);
  EXPECT_NE(refusal("turbo", house).find("unknown profile 'turbo'"), std::string::npos);
  EXPECT_NE(refusal(dir.write("list.yaml", "- 1\n"), house).find("mapping"), std::string::npos);
}
