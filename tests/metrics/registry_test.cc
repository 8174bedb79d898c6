#include "pmf/metrics/registry.h"

#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace pmf::metrics {
namespace {

TEST(RegistryTest, CountersRenderHelpTypeAndOneLinePerLabelSetInLabelOrder) {
  Registry registry;
  Family<Counter>& calls =
      registry.AddCounter("pmf_rpc_calls_total", "Calls by method and code.", {"method", "code"});
  calls.With({"Analyze", "OK"}).Increment(3);
  calls.With({"Analyze", "INVALID_ARGUMENT"}).Increment();
  calls.With({"Analyze", "OK"}).Increment();
  EXPECT_EQ(registry.Render(),
            "# HELP pmf_rpc_calls_total Calls by method and code.\n"
            "# TYPE pmf_rpc_calls_total counter\n"
            "pmf_rpc_calls_total{method=\"Analyze\",code=\"INVALID_ARGUMENT\"} 1\n"
            "pmf_rpc_calls_total{method=\"Analyze\",code=\"OK\"} 4\n");
}

TEST(RegistryTest, FamiliesRenderSortedByNameAndUnlabelledOnesStartAtZero) {
  Registry registry;
  registry.AddGauge("pmf_b", "B.").With({}).Set(2.5);
  registry.AddCounter("pmf_a_total", "A.");
  registry.AddGauge("pmf_c", "Labelled, no series yet.", {"model"});
  EXPECT_EQ(registry.Render(),
            "# HELP pmf_a_total A.\n"
            "# TYPE pmf_a_total counter\n"
            "pmf_a_total 0\n"
            "# HELP pmf_b B.\n"
            "# TYPE pmf_b gauge\n"
            "pmf_b 2.5\n"
            "# HELP pmf_c Labelled, no series yet.\n"
            "# TYPE pmf_c gauge\n");
}

TEST(RegistryTest, HistogramBucketsAreCumulativeWithInfSumAndCount) {
  Registry registry;
  // Binary fractions, so the sum is exact.
  Family<Histogram>& stages = registry.AddHistogram("pmf_stage_duration_seconds", "Stage time.",
                                                    {"stage"}, {/*le=*/0.25, 0.5, 1});
  Histogram& pose = stages.With({"pose"});
  pose.Observe(0.125);  // first bucket
  pose.Observe(0.25);   // on a bound: counted in it (le = less or equal)
  pose.Observe(0.75);   // third
  pose.Observe(4.0);    // above every bound: +Inf only
  EXPECT_EQ(registry.Render(),
            "# HELP pmf_stage_duration_seconds Stage time.\n"
            "# TYPE pmf_stage_duration_seconds histogram\n"
            "pmf_stage_duration_seconds_bucket{stage=\"pose\",le=\"0.25\"} 2\n"
            "pmf_stage_duration_seconds_bucket{stage=\"pose\",le=\"0.5\"} 2\n"
            "pmf_stage_duration_seconds_bucket{stage=\"pose\",le=\"1\"} 3\n"
            "pmf_stage_duration_seconds_bucket{stage=\"pose\",le=\"+Inf\"} 4\n"
            "pmf_stage_duration_seconds_sum{stage=\"pose\"} 5.125\n"
            "pmf_stage_duration_seconds_count{stage=\"pose\"} 4\n");
}

TEST(RegistryTest, UnlabelledHistogramHasOnlyLe) {
  Registry registry;
  registry.AddHistogram("pmf_wait_seconds", "Wait.", {}, {/*le=*/1}).With({}).Observe(0.5);
  EXPECT_EQ(registry.Render(),
            "# HELP pmf_wait_seconds Wait.\n"
            "# TYPE pmf_wait_seconds histogram\n"
            "pmf_wait_seconds_bucket{le=\"1\"} 1\n"
            "pmf_wait_seconds_bucket{le=\"+Inf\"} 1\n"
            "pmf_wait_seconds_sum 0.5\n"
            "pmf_wait_seconds_count 1\n");
}

TEST(RegistryTest, LabelValuesAndHelpAreEscaped) {
  Registry registry;
  registry.AddCounter("pmf_x_total", "Line one\nline \\two", {"name"})
      .With({"a \"quoted\" \\ name\n"})
      .Increment();
  EXPECT_EQ(registry.Render(),
            "# HELP pmf_x_total Line one\\nline \\\\two\n"
            "# TYPE pmf_x_total counter\n"
            "pmf_x_total{name=\"a \\\"quoted\\\" \\\\ name\\n\"} 1\n");
}

TEST(RegistryTest, CallbacksAreReadAtScrapeAndEqualLabelsOfTwoOwnersAddUp) {
  Registry registry;
  int streams_a = 2;
  int streams_b = 3;
  CallbackRegistration a =
      registry.AddCallback("pmf_streams", "Streams.", MetricType::kGauge, {"kind"}, [&] {
        return std::vector<Sample>{{{"camera"}, static_cast<double>(streams_a)}};
      });
  {
    CallbackRegistration b =
        registry.AddCallback("pmf_streams", "Streams.", MetricType::kGauge, {"kind"}, [&] {
          return std::vector<Sample>{{{"camera"}, static_cast<double>(streams_b)}};
        });
    EXPECT_EQ(registry.Render(),
              "# HELP pmf_streams Streams.\n"
              "# TYPE pmf_streams gauge\n"
              "pmf_streams{kind=\"camera\"} 5\n");
  }
  streams_a = 7;  // read again at the next scrape; b is gone with its handle
  EXPECT_EQ(registry.Render(),
            "# HELP pmf_streams Streams.\n"
            "# TYPE pmf_streams gauge\n"
            "pmf_streams{kind=\"camera\"} 7\n");
  a = CallbackRegistration();
  EXPECT_EQ(registry.Render(), "");
}

TEST(RegistryTest, ConcurrentIncrementsAreAllCounted) {
  Registry registry;
  Family<Counter>& calls = registry.AddCounter("pmf_calls_total", "Calls.", {"method"});
  Histogram& waits = registry.AddHistogram("pmf_waits_seconds", "Waits.", {}, {0.5}).With({});
  constexpr int kThreads = 4;
  constexpr int kPerThread = 20000;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      // Each thread makes its own label set too, racing on first use.
      for (int i = 0; i < kPerThread; ++i) {
        calls.With({"Shared"}).Increment();
        calls.With({std::to_string(t)}).Increment();
        waits.Observe(0.25);
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(calls.With({"Shared"}).value(), std::uint64_t{kThreads} * kPerThread);
  for (int t = 0; t < kThreads; ++t) {
    EXPECT_EQ(calls.With({std::to_string(t)}).value(), std::uint64_t{kPerThread});
  }
  const Histogram::Snapshot snapshot = waits.Read();
  EXPECT_EQ(snapshot.bucket_counts[0], std::uint64_t{kThreads} * kPerThread);
  EXPECT_DOUBLE_EQ(snapshot.sum, 0.25 * kThreads * kPerThread);  // 0.25 adds up exactly
}

}  // namespace
}  // namespace pmf::metrics
