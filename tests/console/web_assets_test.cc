#include "web_assets.h"

#include <gtest/gtest.h>

namespace pmf::console {
namespace {

TEST(WebAssetsTest, RootIsTheIndexPage) {
  const std::optional<WebAsset> index = FindWebAsset("/");
  ASSERT_TRUE(index.has_value());
  EXPECT_EQ(index->content_type, "text/html; charset=utf-8");
  EXPECT_NE(index->body.find("<script src=\"/console.js\"></script>"), std::string_view::npos);
}

TEST(WebAssetsTest, EveryPageFileIsEmbeddedWithItsType) {
  EXPECT_EQ(FindWebAsset("/console.js")->content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(FindWebAsset("/console.css")->content_type, "text/css; charset=utf-8");
  EXPECT_NE(FindWebAsset("/login.html")->body.find("/api/login"), std::string_view::npos);
  EXPECT_FALSE(FindWebAsset("/secret.txt").has_value());
  EXPECT_FALSE(FindWebAsset("/../console.js").has_value());
}

// The pages load nothing from elsewhere: a robot's console works offline.
TEST(WebAssetsTest, NoPageNamesAnExternalUrl) {
  for (const EmbeddedFile& file : EmbeddedWebFiles()) {
    EXPECT_EQ(file.body.find("http://"), std::string_view::npos) << file.path;
    EXPECT_EQ(file.body.find("https://"), std::string_view::npos) << file.path;
  }
}

}  // namespace
}  // namespace pmf::console
