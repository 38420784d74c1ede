// The user's reference stays complete: docs/scene.md names every key the scene parser accepts.
// The keys come from the parser's own lists (scene_keys()), so a key added to the reader without
// a line in the reference fails here, by name.
#include "scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

namespace {

std::string read_doc(const std::string& relative) {
  std::ifstream in(std::string(FDEMCL_SOURCE_DIR) + "/" + relative, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

bool has_key(const std::vector<std::string>& keys, const std::string& key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

} // namespace

// scene_keys() walks nested tables and the history keys, not only the top level.
TEST(Docs, SceneKeysReachNestedTablesAndHistories) {
  const auto keys = fdemcl::scene_keys();
  for (const char* key :
       {"run.end_time", "material.young", "joint.kn", "borehole.peak_pressure",
        "borehole.explosive", "borehole.explosive.density", "boundary.wave", "boundary.wave.kind",
        "mesh.parameters", "output.oversize", "history.frequency", "history.table"})
    EXPECT_TRUE(has_key(keys, key)) << key;
}

TEST(Docs, SceneReferenceNamesEveryKey) {
  const std::string doc = read_doc("docs/scene.md");
  ASSERT_FALSE(doc.empty()) << "cannot read docs/scene.md";
  for (const std::string& key : fdemcl::scene_keys())
    EXPECT_NE(doc.find("`" + key + "`"), std::string::npos)
        << "docs/scene.md does not document the scene key `" << key << "`";
}
