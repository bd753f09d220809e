#include "base/metrics.h"

#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace mural::metrics {
namespace {

using ::testing::HasSubstr;

TEST(MetricsTest, CountersAndGaugesWithLabelsAreWrittenSortedByLabelValues) {
  Registry r;
  Family<Counter>& trials =
      r.AddCounter("mural_trials_total", "Trials run.", {"phase", "opponents"});
  trials.With({"train", "3"}).Add(8);
  trials.With({"apply", "1"}).Add();
  trials.With({"train", "3"}).Add(2.5);
  r.AddGauge("mural_workers_active", "Workers heard from lately.").With({}).Set(-2);
  EXPECT_EQ(r.Expose(),
            "# HELP mural_trials_total Trials run.\n"
            "# TYPE mural_trials_total counter\n"
            "mural_trials_total{phase=\"apply\",opponents=\"1\"} 1\n"
            "mural_trials_total{phase=\"train\",opponents=\"3\"} 10.5\n"
            "# HELP mural_workers_active Workers heard from lately.\n"
            "# TYPE mural_workers_active gauge\n"
            "mural_workers_active -2\n");
}

TEST(MetricsTest, AnUnlabelledMetricIsWrittenFromTheStartALabelledOneOnceUsed) {
  Registry r;
  r.AddCounter("a_total", "A.");
  r.AddCounter("b_total", "B.", {"x"});
  EXPECT_EQ(r.Expose(),
            "# HELP a_total A.\n# TYPE a_total counter\na_total 0\n"
            "# HELP b_total B.\n# TYPE b_total counter\n");
}

TEST(MetricsTest, LabelValuesAndHelpAreEscaped) {
  Registry r;
  r.AddGauge("g", "Help with a \\ backslash\nand a newline, \"quotes\" kept.", {"v"})
      .With({"a\\b \"c\"\nd"})
      .Set(1);
  EXPECT_EQ(r.Expose(),
            "# HELP g Help with a \\\\ backslash\\nand a newline, \"quotes\" kept.\n"
            "# TYPE g gauge\n"
            "g{v=\"a\\\\b \\\"c\\\"\\nd\"} 1\n");
}

TEST(MetricsTest, AHistogramHasCumulativeBucketsUpToInfThenSumAndCount) {
  Registry r;
  Family<Histogram>& h =
      r.AddHistogram("mural_report_seconds", "Report latency.", {"phase"}, {0.25, 0.5, 1});
  Histogram& train = h.With({"train"});
  for (double v : {0.125, 0.25, 0.375, 2.0}) train.Observe(v);  // 0.25 is in le="0.25"
  EXPECT_EQ(r.Expose(),
            "# HELP mural_report_seconds Report latency.\n"
            "# TYPE mural_report_seconds histogram\n"
            "mural_report_seconds_bucket{phase=\"train\",le=\"0.25\"} 2\n"
            "mural_report_seconds_bucket{phase=\"train\",le=\"0.5\"} 3\n"
            "mural_report_seconds_bucket{phase=\"train\",le=\"1\"} 3\n"
            "mural_report_seconds_bucket{phase=\"train\",le=\"+Inf\"} 4\n"
            "mural_report_seconds_sum{phase=\"train\"} 2.75\n"
            "mural_report_seconds_count{phase=\"train\"} 4\n");
}

TEST(MetricsTest, AnUnlabelledHistogramStartsAtZero) {
  Registry r;
  r.AddHistogram("h_seconds", "H.", {}, {1});
  EXPECT_EQ(r.Expose(),
            "# HELP h_seconds H.\n# TYPE h_seconds histogram\n"
            "h_seconds_bucket{le=\"1\"} 0\nh_seconds_bucket{le=\"+Inf\"} 0\n"
            "h_seconds_sum 0\nh_seconds_count 0\n");
}

TEST(MetricsTest, ValuesAreSpelledAsTheFormatReadsThem) {
  EXPECT_EQ(FormatValue(0), "0");
  EXPECT_EQ(FormatValue(-0.0), "0");
  EXPECT_EQ(FormatValue(1234567), "1234567");
  EXPECT_EQ(FormatValue(0.1), "0.1");
  EXPECT_EQ(FormatValue(0.001), "0.001");
  EXPECT_EQ(FormatValue(2.5e-7), "2.5e-07");
  EXPECT_EQ(FormatValue(1e300), "1e+300");
  EXPECT_EQ(FormatValue(1.0 / 0.0), "+Inf");
  EXPECT_EQ(FormatValue(-1.0 / 0.0), "-Inf");
  EXPECT_EQ(FormatValue(0.0 / 0.0), "NaN");
}

TEST(MetricsTest, ExponentialBuckets) {
  EXPECT_EQ(ExponentialBuckets(0.001, 10, 4), (std::vector<double>{0.001, 0.01, 0.1, 1}));
  EXPECT_EQ(ExponentialBuckets(1, 2, 3), (std::vector<double>{1, 2, 4}));
}

TEST(MetricsTest, CollectHooksRunBeforeEveryExposeAndMayRebuildAFamily) {
  Registry r;
  Family<Gauge>& jobs = r.AddGauge("mural_jobs", "Jobs by state.", {"state"});
  int scrapes = 0;
  r.OnCollect([&] {
    jobs.Clear();
    ++scrapes;
    jobs.With({scrapes == 1 ? "training" : "done"}).Set(scrapes);
  });
  EXPECT_THAT(r.Expose(), HasSubstr("mural_jobs{state=\"training\"} 1\n"));
  const std::string second = r.Expose();
  EXPECT_THAT(second, HasSubstr("mural_jobs{state=\"done\"} 2\n"));
  EXPECT_FALSE(absl::StrContains(second, "training"));
}

TEST(MetricsTest, ProcessMetricsAreReadFromProc) {
  Registry r;
  AddProcessMetrics(r);
  std::vector<char> touched(64 << 20, 1);  // resident: at least this much
  const std::string text = r.Expose();
  for (const char* name : {"process_cpu_seconds_total ", "process_resident_memory_bytes ",
                           "process_virtual_memory_bytes ", "process_start_time_seconds ",
                           "process_open_fds ", "process_threads "}) {
    EXPECT_THAT(text, HasSubstr(std::string("\n") + name)) << name;
  }
  double rss = 0;
  for (absl::string_view line : absl::StrSplit(text, '\n')) {
    if (absl::ConsumePrefix(&line, "process_resident_memory_bytes ")) {
      ASSERT_TRUE(absl::SimpleAtod(line, &rss)) << line;
    }
  }
  EXPECT_GE(rss, static_cast<double>(touched.size()));
  EXPECT_EQ(touched[touched.size() / 2], 1);
}

TEST(MetricsTest, ConcurrentUpdatesAreAllCounted) {
  Registry r;
  Family<Counter>& c = r.AddCounter("c_total", "C.", {"t"});
  Histogram& h = r.AddHistogram("h", "H.", {}, {0.5}).With({});
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 10000; ++i) {
        c.With({t % 2 ? "odd" : "even"}).Add();
        h.Observe(i % 2);
        if (i % 1000 == 0) r.Expose();
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(c.With({"odd"}).value(), 20000);
  EXPECT_EQ(c.With({"even"}).value(), 20000);
  const Histogram::Snapshot s = h.snapshot();
  EXPECT_EQ(s.count, 40000u);
  EXPECT_EQ(s.buckets[0], 20000u);
  EXPECT_EQ(s.sum, 20000);
}

}  // namespace
}  // namespace mural::metrics
