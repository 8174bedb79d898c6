#include "pmf/metrics/text_format.h"

#include <limits>

#include <gtest/gtest.h>

namespace pmf::metrics {
namespace {

TEST(TextFormatTest, ValuesAreShortestRoundTripText) {
  EXPECT_EQ(FormatValue(3), "3");
  EXPECT_EQ(FormatValue(0.005), "0.005");
  EXPECT_EQ(FormatValue(-2.5), "-2.5");
  EXPECT_EQ(FormatValue(1e-4), "0.0001");  // decimals from 1e-4 on, as Go's client
  EXPECT_EQ(FormatValue(300), "300");
  EXPECT_EQ(FormatValue(1798198295.1676738), "1798198295.1676738");  // a Unix time
  EXPECT_EQ(FormatValue(1e-5), "1e-05");
  EXPECT_EQ(FormatValue(1e20), "1e+20");
  EXPECT_EQ(FormatValue(std::numeric_limits<double>::infinity()), "+Inf");
  EXPECT_EQ(FormatValue(-std::numeric_limits<double>::infinity()), "-Inf");
  EXPECT_EQ(FormatValue(std::numeric_limits<double>::quiet_NaN()), "NaN");
}

TEST(TextFormatTest, LabelValuesEscapeBackslashQuoteAndNewline) {
  EXPECT_EQ(EscapeLabelValue(R"(C:\dir)"), R"(C:\\dir)");
  EXPECT_EQ(EscapeLabelValue(R"(say "hi")"), R"(say \"hi\")");
  EXPECT_EQ(EscapeLabelValue("two\nlines"), R"(two\nlines)");
  EXPECT_EQ(EscapeLabelValue("plain"), "plain");
}

TEST(TextFormatTest, HelpEscapesBackslashAndNewlineButNotQuotes) {
  EXPECT_EQ(EscapeHelp("a \"b\" \\ c\nd"), R"(a "b" \\ c\nd)");
}

TEST(TextFormatTest, NamesFollowPrometheusRules) {
  EXPECT_TRUE(IsValidMetricName("pmf_rpc_calls_total"));
  EXPECT_TRUE(IsValidMetricName("job:pmf_rpc:rate5m"));
  EXPECT_FALSE(IsValidMetricName("9lives"));
  EXPECT_FALSE(IsValidMetricName("has-dash"));
  EXPECT_FALSE(IsValidMetricName(""));
  EXPECT_TRUE(IsValidLabelName("method"));
  EXPECT_FALSE(IsValidLabelName("a:b"));
  EXPECT_FALSE(IsValidLabelName("__name__"));
}

}  // namespace
}  // namespace pmf::metrics
