// The printed fit table (FormatFitTable, fit/src/fit_report.cc) of a result
// made by hand, one coefficient of each status: a fitted law shows its
// value, standard error, both intervals and cases in aligned columns; a
// not-identifiable or not-converged law says so with its reason and case
// count; a law not asked for reads "not fitted"; then one line per law and
// the cases left out of the validity domain.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "impactfit/fit/law_fits.h"

namespace impactfit::fit {
namespace {
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

CoefficientEstimate Estimate(const char* name, const char* law, double published, EstimateStatus s) {
  CoefficientEstimate e;
  e.name = name;
  e.law = law;
  e.published = published;
  e.status = s;
  return e;
}

FitChainResult Result() {
  FitChainResult r;
  CoefficientEstimate fitted = Estimate("a1_slope", "a1", 0.5, EstimateStatus::kFitted);
  fitted.value = 0.4375;
  fitted.std_error = 0.0125;
  fitted.ci95 = std::pair{0.41, 0.465};
  fitted.bootstrap_ci95 = std::pair{0.405, 0.47};
  fitted.cases = 12;
  CoefficientEstimate fitted_no_boot = Estimate("a1_intercept", "a1", -2, EstimateStatus::kFitted);
  fitted_no_boot.value = -1.75;
  fitted_no_boot.std_error = 0.25;
  fitted_no_boot.ci95 = std::pair{-2.25, -1.25};
  fitted_no_boot.cases = 12;
  CoefficientEstimate ni = Estimate("a2_quad", "b", 1e-4, EstimateStatus::kNotIdentifiable);
  ni.reason = "only 1 distinct alpha0 value (the quadratic a2(alpha0) needs 3)";
  ni.cases = 7;
  CoefficientEstimate nc = Estimate("ur_coeff", "ur", 3, EstimateStatus::kNotConverged);
  nc.termination = "NO_CONVERGENCE";
  nc.reason = "fit did not converge (NO_CONVERGENCE)";
  nc.cases = 9;
  CoefficientEstimate nr = Estimate("c1_amp", "c1", 0.75, EstimateStatus::kNotRequested);
  r.coefficients = {fitted, fitted_no_boot, ni, nc, nr};
  LawFitResult a1;
  a1.law = "a1";
  a1.converged = true;
  a1.termination = "CONVERGENCE";
  a1.iterations = 6;
  a1.sigma = 0.0125;
  a1.cases_used = std::vector<std::string>(12, "C");
  a1.dof = 10;
  a1.excluded = {{"C07", "no peak"}, {"C08", "no peak"}};
  a1.note = "alpha0 centred at 60";
  LawFitResult ur;
  ur.law = "ur";
  ur.converged = false;
  ur.termination = "NO_CONVERGENCE";
  ur.message = "Maximum number of iterations reached";
  LawFitResult kres;
  kres.law = "kres";
  kres.converged = true;
  kres.whitened = true;
  kres.termination = "CONVERGENCE";
  kres.iterations = 3;
  kres.sigma = 1.5;
  kres.cases_used = std::vector<std::string>(5, "C");
  kres.dof = 3;
  r.laws = {a1, ur, kres};
  r.cases_in = 20;
  r.outside_domain = {{"X9", "outside the validity domain: Fr0 = 14 (must be < 12)"}};
  return r;
}

std::vector<std::string> Lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string LineOf(const std::vector<std::string>& lines, const std::string& start) {
  for (const auto& l : lines)
    if (l.rfind(start, 0) == 0) return l;
  return "(no line starting with " + start + ")";
}

// The words of a table row (columns are separated by two blanks or more).
std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == ' ' && i + 1 < line.size() && line[i + 1] == ' ') {
      if (!cur.empty()) cells.push_back(cur);
      cur.clear();
      while (i + 1 < line.size() && line[i + 1] == ' ') ++i;
      continue;
    }
    cur += line[i];
  }
  while (!cur.empty() && cur.back() == ' ') cur.pop_back();
  if (!cur.empty()) cells.push_back(cur);
  return cells;
}

TEST(FitReport, FittedRowsHoldValueErrorIntervalsAndCasesInAlignedColumns) {
  const auto lines = Lines(FormatFitTable(Result()));
  ASSERT_GE(lines.size(), 6u);
  EXPECT_EQ(Cells(lines[0]), (std::vector<std::string>{"name", "law", "published", "fitted", "std. error",
                                                       "95 % CI", "bootstrap 95 % CI", "cases"}));
  EXPECT_EQ(Cells(LineOf(lines, "a1_slope ")),
            (std::vector<std::string>{"a1_slope", "a1", "0.5", "0.4375", "0.0125", "[0.41, 0.465]",
                                      "[0.405, 0.47]", "12"}));
  // No bootstrap interval: a dash in its place.
  EXPECT_EQ(Cells(LineOf(lines, "a1_intercept ")),
            (std::vector<std::string>{"a1_intercept", "a1", "-2", "-1.75", "0.25", "[-2.25, -1.25]", "-",
                                      "12"}));
  // Every column starts at the same place in the header and the fitted rows.
  const std::string& h = lines[0];
  for (const auto& [start, law, published] :
       {std::tuple{"a1_slope ", "a1", "0.5"}, std::tuple{"a1_intercept ", "a1", "-2"},
        std::tuple{"c1_amp ", "c1", "0.75"}}) {
    const std::string row = LineOf(lines, start);
    EXPECT_EQ(row.substr(h.find("law"), 3), std::string(law) + " ") << row;
    EXPECT_EQ(row.substr(h.find("published"), std::string(published).size() + 1),
              std::string(published) + " ")
        << row;
  }
  EXPECT_EQ(LineOf(lines, "a1_slope ").find("0.4375"), h.find("fitted"));
  EXPECT_EQ(LineOf(lines, "a1_slope ").find("[0.41"), h.find("95 % CI"));
}

TEST(FitReport, UnfittedLawsSayWhyWithTheirCases) {
  const auto lines = Lines(FormatFitTable(Result()));
  const std::string ni = LineOf(lines, "a2_quad ");
  EXPECT_EQ(Cells(ni), (std::vector<std::string>{
                           "a2_quad", "b", "0.0001",
                           "not identifiable: only 1 distinct alpha0 value (the quadratic a2(alpha0) "
                           "needs 3)",
                           "(cases 7)"}));
  const std::string nc = LineOf(lines, "ur_coeff ");
  EXPECT_EQ(Cells(nc),
            (std::vector<std::string>{"ur_coeff", "ur", "3", "not converged (NO_CONVERGENCE)", "(cases 9)"}));
  // Not asked for: a short "not fitted" in the table's columns, no cases.
  EXPECT_EQ(Cells(LineOf(lines, "c1_amp ")),
            (std::vector<std::string>{"c1_amp", "c1", "0.75", "not fitted", "-", "-", "-", "-"}));
  // No value is printed for them.
  for (const std::string& l : {ni, nc}) EXPECT_THAT(l, Not(HasSubstr("[")));
}

TEST(FitReport, OneLinePerLawThenTheCasesLeftOut) {
  const auto lines = Lines(FormatFitTable(Result()));
  EXPECT_EQ(LineOf(lines, "law a1:"),
            "law a1: CONVERGENCE, 6 iterations, sigma = 0.0125 (unit weights), 12 cases, dof 10; "
            "2 cases excluded; alpha0 centred at 60");
  EXPECT_EQ(LineOf(lines, "law ur:"), "law ur: NO_CONVERGENCE: Maximum number of iterations reached");
  EXPECT_EQ(LineOf(lines, "law kres:"),
            "law kres: CONVERGENCE, 3 iterations, sigma = 1.5 (whitened by per-case standard errors), "
            "5 cases, dof 3");
  const std::string text = FormatFitTable(Result());
  EXPECT_THAT(text, HasSubstr("\n1 of 20 cases left out (outside the validity domain):\n"
                              "  X9: outside the validity domain: Fr0 = 14 (must be < 12)\n"));
  // The law lines follow the table after one blank line, in the result's order.
  const auto blank = std::find(lines.begin(), lines.end(), std::string());
  ASSERT_NE(blank, lines.end());
  EXPECT_THAT(*(blank + 1), StartsWith("law a1:"));
  EXPECT_THAT(*(blank + 2), StartsWith("law ur:"));
  EXPECT_THAT(*(blank + 3), StartsWith("law kres:"));
}

TEST(FitReport, NothingLeftOutSaysNothingAboutIt) {
  FitChainResult r = Result();
  r.outside_domain.clear();
  EXPECT_THAT(FormatFitTable(r), Not(HasSubstr("left out")));
}

}  // namespace
}  // namespace impactfit::fit
