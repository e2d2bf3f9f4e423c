#include "svr/dds/topics.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "svr/dds/topic_names.h"
#include "svr/dds/type_registry.h"

namespace svr::dds {
namespace {

TEST(KnownTopics, NamesAreValidUniqueAndTypesCompiledIn) {
  std::set<std::string> seen;
  for (const TopicSpec& topic : KnownTopics()) {
    EXPECT_NO_THROW(ToDdsTopicName(topic.name)) << topic.name;
    EXPECT_TRUE(seen.insert(topic.name).second) << "listed twice: " << topic.name;
    EXPECT_NE(TypeRegistry::Instance().FindByRosName(topic.ros_type), nullptr)
        << topic.name << " has type " << topic.ros_type << ", which idl/ does not define";
  }
}

// docs/topics.md is the authoritative table for people; this keeps it equal to the code.
TEST(KnownTopics, DocsTopicsMdHoldsTheGeneratedTable) {
  const std::string path = std::string(SVR_SOURCE_DIR) + "/docs/topics.md";
  std::ifstream file(path);
  ASSERT_TRUE(file) << "cannot read " << path;
  std::stringstream text;
  text << file.rdbuf();
  const std::string doc = text.str();
  const std::string begin = "<!-- BEGIN GENERATED: svr docs topics -->\n";
  const std::string end = "<!-- END GENERATED -->";
  const auto from = doc.find(begin);
  const auto to = doc.find(end);
  ASSERT_NE(from, std::string::npos) << path << " lacks the marker " << begin;
  ASSERT_NE(to, std::string::npos) << path << " lacks the marker " << end;
  EXPECT_EQ(doc.substr(from + begin.size(), to - from - begin.size()), RenderTopicTable())
      << "docs/topics.md is out of date: regenerate the table with `build/tools/svr/svr docs topics`";
}

}  // namespace
}  // namespace svr::dds
