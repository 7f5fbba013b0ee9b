// The resolution study's table (bench/resolution_table.h) on a synthetic
// record set whose numbers are worked out by hand in the comments.
#include "resolution_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace impactfit::bench {
namespace {

constexpr std::size_t kF = static_cast<std::size_t>(Quantity::kFMax);
constexpr std::size_t kT = static_cast<std::size_t>(Quantity::kPeriod);

RunRecord Run(const std::string& name, double dh, double safety, std::uint64_t seed, double f_max,
              std::optional<double> period = 1.0) {
  RunRecord r;
  r.case_name = name;
  r.d_over_h0 = dh;
  r.D_m = 3 * dh;
  r.time_step_safety = safety;
  r.seed = seed;
  r.particles = 1000 * static_cast<double>(seed);  // means: 1500 with seeds 1 and 2
  r.steps = 10;
  r.wall_s = 2;
  r.ns_per_particle_step = 100;
  for (auto& v : r.values) v = 5.0;
  r.values[kF] = f_max;
  r.values[kT] = period;
  if (!period) r.notes[kT] = "not identifiable: no oscillation";
  return r;
}

StudyGrid Grid() {
  StudyGrid g;
  g.cases = {"A", "B", "C"};
  g.d_over_h0 = {0.2, 0.1, 0.05};
  g.default_safety = 0.2;
  return g;
}

std::vector<RunRecord> Records() {
  return {
      // Reference (finest D/h0 0.05, safety 0.2): f_max 100, 102 -> mean 101, sd 2/sqrt(2).
      Run("A", 0.05, 0.2, 1, 100), Run("A", 0.05, 0.2, 2, 102),
      // 0.2: mean 111, error +10/101 = +9.901 %; combined SE sqrt(2/2 + 2/2) = 1.414,
      // 10 > 2 x 1.414: an error. T missing in seed 2: one value, scatter unknown.
      Run("A", 0.2, 0.2, 1, 110), Run("A", 0.2, 0.2, 2, 112, std::nullopt),
      // 0.1: mean 102, +0.990 %, 1 < 2.83: within scatter.
      Run("A", 0.1, 0.2, 1, 101), Run("A", 0.1, 0.2, 2, 103),
      // 0.1 at safety 0.1, one seed: 150 is far off, but its scatter is unknown.
      Run("A", 0.1, 0.1, 1, 150),
      // B has no run at the finest D/h0.
      Run("B", 0.2, 0.2, 1, 50), Run("B", 0.2, 0.2, 2, 52),
  };
}

TEST(ResolutionTable, ReferenceIsTheFinestAtTheDefaultSafetyAndRowsAreSorted) {
  const auto tables = BuildTables(Records(), Grid());
  ASSERT_EQ(tables.size(), 3u);
  const CaseTable& a = tables[0];
  EXPECT_EQ(a.case_name, "A");
  EXPECT_TRUE(a.has_reference);
  EXPECT_TRUE(a.problem.empty()) << a.problem;
  ASSERT_EQ(a.rows.size(), 4u);
  // Coarsest first; at equal D/h0 the smaller safety first.
  EXPECT_DOUBLE_EQ(a.rows[0].d_over_h0, 0.2);
  EXPECT_DOUBLE_EQ(a.rows[1].time_step_safety, 0.1);
  EXPECT_DOUBLE_EQ(a.rows[2].time_step_safety, 0.2);
  EXPECT_DOUBLE_EQ(a.rows[3].d_over_h0, 0.05);
  EXPECT_TRUE(a.rows[3].is_reference);
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(a.rows[static_cast<std::size_t>(k)].is_reference);
  const QuantityStats& ref = a.rows[3].q[kF];
  EXPECT_EQ(ref.verdict, Verdict::kReference);
  EXPECT_DOUBLE_EQ(*ref.mean, 101.0);
  EXPECT_NEAR(*ref.sd, std::sqrt(2.0), 1e-12);  // |100 - 102| / sqrt(2)
  EXPECT_DOUBLE_EQ(*ref.error_rel, 0.0);
  EXPECT_EQ(a.rows[3].seeds, 2);
  EXPECT_DOUBLE_EQ(a.rows[3].particles, 1500.0);
}

TEST(ResolutionTable, ErrorAndWithinScatterVerdicts) {
  const CaseTable a = BuildTables(Records(), Grid())[0];
  const QuantityStats& coarse = a.rows[0].q[kF];
  EXPECT_NEAR(*coarse.error_rel, 10.0 / 101.0, 1e-12);
  EXPECT_NEAR(*coarse.sd_rel, std::sqrt(2.0) / 101.0, 1e-12);
  EXPECT_NEAR(*coarse.combined_se, std::sqrt(2.0), 1e-12);
  EXPECT_EQ(coarse.verdict, Verdict::kError);
  const QuantityStats& mid = a.rows[2].q[kF];
  EXPECT_NEAR(*mid.error_rel, 1.0 / 101.0, 1e-12);
  EXPECT_EQ(mid.verdict, Verdict::kWithinScatter);
  // Equal values everywhere (the other quantities are 5.0): sd 0, no difference.
  EXPECT_EQ(a.rows[2].q[0 + static_cast<std::size_t>(Quantity::kHRes)].verdict,
            Verdict::kWithinScatter);
}

TEST(ResolutionTable, OneSeedMeansScatterUnknownNotWithinScatter) {
  const CaseTable a = BuildTables(Records(), Grid())[0];
  const QuantityStats& single = a.rows[1].q[kF];
  EXPECT_EQ(a.rows[1].seeds, 1);
  EXPECT_NEAR(*single.error_rel, 49.0 / 101.0, 1e-12);  // the error is still reported
  EXPECT_FALSE(single.sd.has_value());
  EXPECT_FALSE(single.combined_se.has_value());
  EXPECT_EQ(single.verdict, Verdict::kUnknown);
  EXPECT_EQ(single.note, "one seed: scatter unknown");
  EXPECT_STREQ(ToString(single.verdict), "n/a");
  // A quantity one seed could not give: n = 1 in that row, n/a as well.
  const QuantityStats& period = a.rows[0].q[kT];
  EXPECT_EQ(period.n, 1);
  EXPECT_EQ(period.verdict, Verdict::kUnknown);
  ASSERT_EQ(a.notes.size(), 1u);
  EXPECT_EQ(a.notes[0], "D/h0 0.2 safety 0.2 seed 2: T: not identifiable: no oscillation");
}

TEST(ResolutionTable, MissingReferenceAndMissingCaseAreSaid) {
  const auto tables = BuildTables(Records(), Grid());
  const CaseTable& b = tables[1];
  EXPECT_FALSE(b.has_reference);
  EXPECT_EQ(b.problem,
            "case B: the reference run (finest D/h0 = 0.05 at safety 0.2) is missing: no error "
            "is computed; run it (rerun the study, it resumes)");
  ASSERT_EQ(b.rows.size(), 1u);
  EXPECT_DOUBLE_EQ(*b.rows[0].q[kF].mean, 51.0);  // the means are still there
  EXPECT_FALSE(b.rows[0].q[kF].error_rel.has_value());
  EXPECT_EQ(b.rows[0].q[kF].verdict, Verdict::kUnknown);
  const CaseTable& c = tables[2];
  EXPECT_TRUE(c.rows.empty());
  EXPECT_EQ(c.problem, "case C: no run finished; nothing to compare");
}

TEST(ResolutionTable, MarkdownShowsMarksReferenceAndProblems) {
  const auto tables = BuildTables(Records(), Grid());
  const std::string a = FormatMarkdown(tables[0]);
  EXPECT_NE(a.find("| 0.2 | 0.6 | 0.2 | 2 | 1500 | 10 | 2.0 | 100.0 | +9.90 (1.40) ERR |"),
            std::string::npos)
      << a;
  EXPECT_NE(a.find("+0.99 (1.40) ok"), std::string::npos) << a;
  EXPECT_NE(a.find("+48.51 (n/a) n/a"), std::string::npos) << a;
  EXPECT_NE(a.find("+0.00 (1.40) ref"), std::string::npos) << a;
  EXPECT_NE(a.find("reference (D/h0 0.05, safety 0.2, 2 seed(s)): f_max = 101 +- 1.4 kN/m"),
            std::string::npos)
      << a;
  EXPECT_NE(FormatMarkdown(tables[1]).find("problem: case B: the reference run"), std::string::npos);
  // A doubtful value is used and counted, not listed.
  auto records = Records();
  records[0].doubtful[kT] = true;
  const std::string d = FormatMarkdown(BuildTables(records, Grid())[0]);
  EXPECT_NE(d.find("doubtful extractions (values used; the reasons are in runs.csv): T in 1 run(s)\n"),
            std::string::npos)
      << d;
}

TEST(ResolutionTable, LabelsAndFractions) {
  EXPECT_EQ(SettingLabel(1.0 / 15), "0.067");
  EXPECT_EQ(SettingLabel(0.2), "0.2");
  EXPECT_EQ(SettingLabel(0.05), "0.05");
  EXPECT_DOUBLE_EQ(SnapToFraction(0.067), 1.0 / 15);
  EXPECT_DOUBLE_EQ(SnapToFraction(0.133), 2.0 / 15);
  EXPECT_DOUBLE_EQ(SnapToFraction(0.2), 0.2);
  EXPECT_DOUBLE_EQ(SnapToFraction(0.05), 0.05);
  EXPECT_DOUBLE_EQ(SnapToFraction(0.123), 0.123);  // no p/q, q <= 30, within 5e-4
  EXPECT_NEAR(SnapToFraction(0.067) * 3, 0.2, 1e-15);
}

// A quick-preset row is a row of its own, never merged with a paper row of
// the same D/h0 and safety, never the reference even at the finest D/h0,
// and labelled "(quick)".
TEST(ResolutionTable, AQuickPresetRowStandsApartAndIsNeverTheReference) {
  std::vector<RunRecord> runs = {bench::Run("A", 0.05, 0.2, 1, 100), bench::Run("A", 0.05, 0.2, 2, 102)};
  for (std::uint64_t seed : {1u, 2u}) {
    RunRecord q = bench::Run("A", 0.05, 0.2, seed, seed == 1 ? 120.0 : 124.0);
    q.preset = "quick";
    runs.push_back(q);
  }
  const auto tables = BuildTables(runs, Grid());
  const CaseTable& a = tables[0];
  ASSERT_EQ(a.rows.size(), 2u);
  EXPECT_EQ(a.rows[0].preset, "paper");
  EXPECT_TRUE(a.rows[0].is_reference);
  EXPECT_EQ(a.rows[1].preset, "quick");
  EXPECT_FALSE(a.rows[1].is_reference);
  // Mean 122 against 101: +20.79 %; combined SE sqrt(8/2 + 2/2) = 2.236: an error.
  ASSERT_TRUE(a.rows[1].q[kF].error_rel.has_value());
  EXPECT_NEAR(*a.rows[1].q[kF].error_rel, 21.0 / 101.0, 1e-12);
  EXPECT_EQ(a.rows[1].q[kF].verdict, Verdict::kError);
  EXPECT_NE(FormatMarkdown(a).find("| 0.05 (quick) |"), std::string::npos) << FormatMarkdown(a);
}

}  // namespace
}  // namespace impactfit::bench
