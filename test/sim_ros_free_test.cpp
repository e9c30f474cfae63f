// The simulator world must build and run without ROS (docs/layout.md): nothing under src/sim or
// include/lifelong_nav/sim may include a ROS header or use ROS logging.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

TEST(SimIsRosFree, NoRosIncludesOrLogging)
{
  const fs::path root(LN_SOURCE_DIR);
  int files = 0;
  for (const fs::path& dir : {root / "src" / "sim", root / "include" / "lifelong_nav" / "sim"})
  {
    ASSERT_TRUE(fs::is_directory(dir)) << dir;
    for (const auto& entry : fs::directory_iterator(dir))
    {
      if (!entry.is_regular_file())
        continue;
      std::ifstream in(entry.path());
      std::stringstream ss;
      ss << in.rdbuf();
      const std::string text = ss.str();
      ++files;
      for (const char* banned : {"#include <ros/", "#include \"ros/", "#include <tf2_ros/", "#include <nav_msgs/",
                                 "#include <geometry_msgs/", "#include <sensor_msgs/", "ROS_INFO", "ROS_WARN",
                                 "ROS_ERROR", "ROS_FATAL", "ROS_DEBUG"})
        EXPECT_EQ(text.find(banned), std::string::npos) << entry.path() << " uses " << banned;
    }
  }
  EXPECT_GE(files, 8);
}
