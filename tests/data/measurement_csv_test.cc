#include "impactfit/data/measurement_csv.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "impactfit/core/error.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
using ::testing::ElementsAre;
using ::testing::HasSubstr;

MeasurementTable Parse(const std::string& text, const MeasurementCsvOptions& o = {}) {
  return ParseMeasurementCsv(text, "lab.csv", o);
}

std::string ErrorOf(const std::string& text, const MeasurementCsvOptions& o = {}) {
  try {
    Parse(text, o);
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "multi-line: " << msg;
    return msg;
  }
  return "no error";
}

const std::vector<double>& Force(const MeasurementTable& m) {
  return m.series.Find(kForceChannel)->values;
}

TEST(MeasurementCsvTest, ReadsSiColumnsAsIs) {
  const auto m = Parse("t_s,force_kN_per_m\n0,1.5\n0.001,2.5\n0.002,-0.25\n");
  EXPECT_THAT(m.series.t_s, ElementsAre(0.0, 0.001, 0.002));
  EXPECT_THAT(Force(m), ElementsAre(1.5, 2.5, -0.25));
  EXPECT_EQ(m.series.Find(kForceChannel)->unit, "kN/m");
  EXPECT_EQ(m.series.Find(kForceChannel)->source_unit, "kN/m");
  EXPECT_EQ(m.reading.step, "read_csv");
  EXPECT_EQ(std::get<std::string>(m.reading.parameters.at("time_unit")), "s");
  EXPECT_EQ(std::get<std::int64_t>(m.reading.parameters.at("rows")), 3);
}

TEST(MeasurementCsvTest, ConvertsMillisecondsToSeconds) {
  const auto m = Parse("t_ms,force_N_per_m\n0,1000\n2.5,2000\n10,500\n");
  EXPECT_THAT(m.series.t_s, ElementsAre(0.0, 0.0025, 0.010));
  EXPECT_THAT(Force(m), ElementsAre(1.0, 2.0, 0.5));  // N/m -> kN/m
  EXPECT_EQ(m.series.Find(kForceChannel)->source_unit, "N/m");
}

TEST(MeasurementCsvTest, DividesTotalForceByTheWidth) {
  MeasurementCsvOptions o;
  o.width_m = 0.25;  // 250 N over a 0.25 m wide channel = 1 kN/m
  const auto n = Parse("time_s,force_N\n0,250\n1,500\n", o);
  EXPECT_THAT(Force(n), ElementsAre(1.0, 2.0));
  EXPECT_EQ(n.series.Find(kForceChannel)->source_unit, "N");
  EXPECT_DOUBLE_EQ(std::get<double>(n.reading.parameters.at("width_m")), 0.25);
  const auto kn = Parse("time [s],Force [kN]\n0,0.5\n1,1\n", o);
  EXPECT_THAT(Force(kn), ElementsAre(2.0, 4.0));
}

TEST(MeasurementCsvTest, UnitsFromOptionsForPlainNames) {
  MeasurementCsvOptions o;
  o.time_unit = "ms";
  o.force_unit = "kN/m";
  const auto m = Parse("t,F\n0,3\n1,4\n", o);
  EXPECT_THAT(m.series.t_s, ElementsAre(0.0, 0.001));
  EXPECT_THAT(Force(m), ElementsAre(3.0, 4.0));
}

TEST(MeasurementCsvTest, DelimiterBomCrlfCommentsAndBlankLines) {
  const std::vector<double> t = {0.0, 0.001, 0.002};
  const std::vector<double> f = {1.0, 2.5, 3.0};
  const std::string variants[] = {
      "t_s;force_kN_per_m\n0;1\n0.001;2.5\n0.002;3\n",
      "t_s\tforce_kN_per_m\n0\t1\n0.001\t2.5\n0.002\t3\n",
      "\xEF\xBB\xBFt_s,force_kN_per_m\r\n0,1\r\n0.001,2.5\r\n0.002,3\r\n",
      "# flume run 12\n\n# logger v2\nt_s,force_kN_per_m\n\n0,1\n# pause\n0.001,2.5\n  \n0.002,3",
      "\"t_s\",\"force_kN_per_m\"\n\"0\",\"1\"\n0.001,2.5\n0.002,3\n",
      "t_s;force_kN_per_m\n0;1\n0,001;2,5\n0,002;3\n",  // decimal comma
  };
  for (const std::string& v : variants) {
    const auto m = Parse(v);
    EXPECT_EQ(m.series.t_s, t) << v;
    EXPECT_EQ(Force(m), f) << v;
  }
  EXPECT_EQ(std::get<std::string>(Parse(variants[0]).reading.parameters.at("delimiter")),
            "semicolon");
  EXPECT_EQ(std::get<std::string>(Parse(variants[1]).reading.parameters.at("delimiter")), "tab");
}

TEST(MeasurementCsvTest, QuotedFieldsFollowRfc4180) {
  // A comma inside quotes is no delimiter; "" is a quote; CRLF ends records;
  // a quoted field may span lines; quoted numbers are numbers.
  MeasurementCsvOptions o;
  o.force_columns = {"load, cell A"};
  o.force_unit = "kN/m";
  const std::string text =
      "t_s,\"load, cell A\",\"note \"\"raw\"\"\"\r\n"
      "0,\"1.5\",\"start, logger on\"\r\n"
      "0.001,2.5,\"two\r\nlines\"\r\n"
      "0.002, \"3\" ,plain\r\n";
  const auto m = Parse(text, o);
  EXPECT_THAT(m.series.t_s, ElementsAre(0.0, 0.001, 0.002));
  EXPECT_THAT(Force(m), ElementsAre(1.5, 2.5, 3.0));
  EXPECT_EQ(std::get<std::string>(m.reading.parameters.at("force_columns")), "load, cell A");
  EXPECT_EQ(std::get<std::string>(m.reading.parameters.at("delimiter")), "comma");
  // Without quotes the comma splits the name.
  EXPECT_THAT(ErrorOf("t_s,load, cell A\n0,1,2\n", o),
              HasSubstr("lab.csv:1: no column \"load, cell A\" (--force-col)"));
  // A record spanning lines is reported at the line it starts on; the next
  // record's line number counts the embedded line break.
  EXPECT_EQ(ErrorOf("t_s,force_kN_per_m,note\n0,1,\"a\nb\"\n0.001,x,c\n"),
            "lab.csv:4: column 2 (force_kN_per_m): \"x\" is not a number");
  EXPECT_EQ(ErrorOf("t_s,force_kN_per_m\n0,\"1\n"),
            "lab.csv:2: column 2: unterminated quoted field (a \" opens it and none closes it)");
  EXPECT_THAT(ErrorOf("t_s,force_kN_per_m\n0,\"1\"2\n"),
              HasSubstr("lab.csv:2: column 2: text after the closing quote"));
  // A quoted delimiter does not count when the delimiter is detected.
  const auto semi = Parse("\"t, s\";force_kN_per_m\n0;1\n1;2\n",
                          [] {
                            MeasurementCsvOptions t;
                            t.time_column = "t, s";
                            t.time_unit = "s";
                            return t;
                          }());
  EXPECT_EQ(std::get<std::string>(semi.reading.parameters.at("delimiter")), "semicolon");
}

TEST(MeasurementCsvTest, MicrosecondsInEveryHeaderStyle) {
  const std::vector<double> t = {0.0, 250e-6, 1e-3};
  for (const std::string header : {"time_us", "t_us", "t [us]", "t [\xC2\xB5s]", "time (\xCE\xBCs)",
                                   "t_\xC2\xB5s"}) {
    const auto m = Parse(header + ",force_kN_per_m\n0,1\n250,2\n1000,3\n");
    ASSERT_EQ(m.series.t_s.size(), t.size()) << header;
    for (std::size_t i = 0; i < t.size(); ++i) EXPECT_DOUBLE_EQ(m.series.t_s[i], t[i]) << header;
    EXPECT_EQ(std::get<std::string>(m.reading.parameters.at("time_unit")), "us") << header;
  }
  MeasurementCsvOptions o;
  o.time_unit = "us";
  const auto plain = Parse("t,force_kN_per_m\n0,1\n500,2\n", o);
  EXPECT_DOUBLE_EQ(plain.series.t_s[1], 500e-6);
  o.time_unit = "\xC2\xB5s";
  EXPECT_DOUBLE_EQ(Parse("t,force_kN_per_m\n0,1\n500,2\n", o).series.t_s[1], 500e-6);
}

TEST(MeasurementCsvTest, HeadersWithTheUnitTwiceAreGuessed) {
  // The header style of `impactfit export` up to 0.1: the name's unit suffix
  // repeated in brackets.
  const auto m = Parse(
      "t_s [s],force_kN_per_m [kN/m],contact_height_m [m],coordination [1]\n"
      "0,1,0.1,2\n0.5,2,0.2,3\n");
  EXPECT_THAT(m.series.t_s, ElementsAre(0.0, 0.5));
  EXPECT_THAT(Force(m), ElementsAre(1.0, 2.0));
  EXPECT_THAT(m.series.Find(kContactHeightChannel)->values, ElementsAre(0.1, 0.2));
  // A suffix that disagrees with the brackets stays part of the name.
  EXPECT_THAT(ErrorOf("t_ms [s],force_kN_per_m\n0,1\n"), HasSubstr("no time column"));
  MeasurementCsvOptions o;
  o.time_column = "t_s";
  o.force_columns = {"force_kN_per_m"};
  EXPECT_THAT(Parse("t_s [s],force_kN_per_m [kN/m]\n0,1\n1,2\n", o).series.t_s,
              ElementsAre(0.0, 1.0));
}

TEST(MeasurementCsvTest, LoadCellsAreSummedOrKept) {
  MeasurementCsvOptions o;
  o.force_columns = {"cell_a_kN", "cell_b_kN"};
  o.width_m = 2.0;
  const std::string text = "t_s,cell_a_kN,cell_b_kN,other\n0,1,3,9\n1,2,4,9\n";
  const auto summed = Parse(text, o);
  EXPECT_THAT(Force(summed), ElementsAre(2.0, 3.0));  // (1+3)/2, (2+4)/2
  EXPECT_EQ(summed.series.channels.size(), 1u);
  o.keep_load_cells = true;
  const auto kept = Parse(text, o);
  ASSERT_EQ(kept.series.channels.size(), 3u);
  EXPECT_THAT(kept.series.Find("load_cell_cell_a_kN")->values, ElementsAre(0.5, 1.0));
  EXPECT_THAT(kept.series.Find("load_cell_cell_b_kN")->values, ElementsAre(1.5, 2.0));
  EXPECT_EQ(std::get<std::string>(kept.reading.parameters.at("load_cells")), "summed_and_kept");
}

TEST(MeasurementCsvTest, OptionalChannelsWithTheirUnits) {
  MeasurementCsvOptions o;
  o.height_column = "h_video";
  const auto m = Parse(
      "t_s,force_kN_per_m,h_video_mm,flow_depth,velocity_m_per_s\n"
      "0,1,0,0.08,2.1\n0.01,2,12.5,0.07,2.0\n",
      o);
  EXPECT_THAT(m.series.Find(kContactHeightChannel)->values, ElementsAre(0.0, 0.0125));
  EXPECT_EQ(m.series.Find(kContactHeightChannel)->source_unit, "mm");
  EXPECT_THAT(m.series.Find("flow_depth_m")->values, ElementsAre(0.08, 0.07));
  EXPECT_THAT(m.series.Find("velocity_m_per_s")->values, ElementsAre(2.1, 2.0));
}

TEST(MeasurementCsvTest, ReadsFromDisk) {
  const test_support::TempDir dir;
  const auto path = dir / "measurement.csv";
  std::ofstream(path) << "t_ms,force_kN_per_m\n0,1\n1,2\n";
  const auto m = ReadMeasurementCsv(path, {});
  std::filesystem::remove(path);
  EXPECT_THAT(m.series.t_s, ElementsAre(0.0, 0.001));
  EXPECT_EQ(std::get<std::string>(m.reading.parameters.at("file")), path.string());
}

// ------------------------------------------------------------ bad input

TEST(MeasurementCsvErrors, MisspeltColumnListsTheAvailableOnes) {
  MeasurementCsvOptions o;
  o.force_columns = {"forse"};
  EXPECT_EQ(ErrorOf("t_s,force_kN,h\n0,1,0\n", o),
            "lab.csv:1: no column \"forse\" (--force-col); available columns: t_s, force_kN, h");
}

TEST(MeasurementCsvErrors, MissingForceColumn) {
  EXPECT_EQ(ErrorOf("t_s,pressure_kPa\n0,1\n"),
            "lab.csv:1: no force column (looked for F, force, load, Fx, force_kN, \"force [N]\"); "
            "available columns: t_s, pressure_kPa; name it with --force-col");
}

TEST(MeasurementCsvErrors, MissingTimeColumn) {
  EXPECT_THAT(ErrorOf("clock,force_kN_per_m\n0,1\n"),
              HasSubstr("lab.csv:1: no time column (looked for t, time"));
}

TEST(MeasurementCsvErrors, NonNumericCellNamesLineAndColumn) {
  EXPECT_EQ(ErrorOf("t_s,force_kN_per_m\n0,1\n# note\n0.001,abc\n"),
            "lab.csv:4: column 2 (force_kN_per_m): \"abc\" is not a number");
  EXPECT_EQ(ErrorOf("t_s,force_kN_per_m\n0,1\n0.001,\n"),
            "lab.csv:3: column 2 (force_kN_per_m): empty cell; expected a number");
  EXPECT_EQ(ErrorOf("t_s,force_kN_per_m\n0,1\n0.001,2,3\n"),
            "lab.csv:3: 3 fields; the header (line 1) has 2");
}

TEST(MeasurementCsvErrors, TimeNotStrictlyIncreasing) {
  EXPECT_EQ(ErrorOf("t_ms,force_kN_per_m\n0,1\n2,1\n2,1\n"),
            "lab.csv:4: column 1 (t_ms): time 2 ms is not after the previous sample's 2 ms; "
            "time must be strictly increasing");
  EXPECT_THAT(ErrorOf("t_ms,force_kN_per_m\n0,1\n2,1\n1,1\n"),
              HasSubstr("lab.csv:4: column 1 (t_ms): time 1 ms is not after"));
}

TEST(MeasurementCsvErrors, NanAndInfinity) {
  EXPECT_EQ(ErrorOf("t_s,force_kN_per_m\n0,1\n0.1,nan\n"),
            "lab.csv:3: column 2 (force_kN_per_m): \"nan\" is NaN or infinite; every value must "
            "be finite");
  EXPECT_THAT(ErrorOf("t_s,force_kN_per_m\n0,inf\n"), HasSubstr("lab.csv:2: column 2"));
  EXPECT_THAT(ErrorOf("t_s,force_kN_per_m\n-Infinity,1\n"),
              HasSubstr("lab.csv:2: column 1 (t_s): \"-Infinity\" is NaN or infinite"));
  EXPECT_THAT(ErrorOf("t_s,force_kN_per_m\n0,1e999\n"), HasSubstr("is NaN or infinite"));
}

TEST(MeasurementCsvErrors, EmptyFileAndOnlyHeader) {
  EXPECT_EQ(ErrorOf(""), "lab.csv: empty file (no header row)");
  EXPECT_EQ(ErrorOf("\n# only comments\n\r\n"), "lab.csv: empty file (no header row)");
  EXPECT_EQ(ErrorOf("# c\nt_s,force_kN_per_m\n\n"),
            "lab.csv: no data rows after the header (line 2)");
}

TEST(MeasurementCsvErrors, UnknownUnits) {
  EXPECT_EQ(ErrorOf("t_s,force [lbf]\n0,1\n"),
            "lab.csv:1: column 2 (force [lbf]): unknown force unit \"lbf\"; must be one of N, "
            "kN, N/m, kN/m");
  EXPECT_EQ(ErrorOf("time (min),force_kN_per_m\n0,1\n"),
            "lab.csv:1: column 1 (time (min)): unknown time unit \"min\"; must be one of s, ms, "
            "us (\xC2\xB5s)");
  MeasurementCsvOptions o;
  o.force_unit = "lbf";
  EXPECT_EQ(ErrorOf("t_s,F\n0,1\n", o),
            "--force-unit = lbf: unknown unit; must be one of N, kN, N/m, kN/m");
  MeasurementCsvOptions conflict;
  conflict.time_unit = "s";
  EXPECT_EQ(ErrorOf("t_ms,force_kN_per_m\n0,1\n", conflict),
            "lab.csv:1: column 1 (t_ms) is in ms but --time-unit = s");
  EXPECT_THAT(ErrorOf("t_s,F\n0,1\n"),
              HasSubstr("lab.csv:1: column 2 (F): no force unit; put it in the header"));
}

TEST(MeasurementCsvErrors, NegativeZeroOrMissingWidth) {
  MeasurementCsvOptions o;
  o.width_m = -0.3;
  EXPECT_EQ(ErrorOf("t_s,force_N\n0,1\n", o),
            "--width = -0.3; must be a finite number > 0 (channel width, m)");
  o.width_m = 0.0;
  EXPECT_EQ(ErrorOf("t_s,force_N\n0,1\n", o),
            "--width = 0; must be a finite number > 0 (channel width, m)");
  EXPECT_EQ(ErrorOf("t_s,force_N\n0,1\n"),
            "lab.csv:1: column 2 (force_N) is a total force in N: --width (channel width, m) is "
            "required to give kN/m");
}

TEST(MeasurementCsvErrors, AmbiguousGuessAndDoubleUse) {
  EXPECT_EQ(ErrorOf("t_s,F_kN,force_kN\n0,1,1\n"),
            "lab.csv:1: several columns could be the force: column 2 (F_kN) and column 3 "
            "(force_kN); choose one with --force-col");
  MeasurementCsvOptions o;
  o.time_column = "F";
  o.force_columns = {"F"};
  o.time_unit = "s";
  o.force_unit = "kN/m";
  EXPECT_EQ(ErrorOf("t_s,F\n0,1\n", o),
            "lab.csv:1: column 2 (F) is chosen twice (as time and as force)");
  MeasurementCsvOptions f;
  f.force_columns = {"t_s"};
  EXPECT_EQ(ErrorOf("t_s,x\n0,1\n", f),
            "lab.csv:1: column 1 (t_s): unknown force unit \"s\"; must be one of N, kN, N/m, kN/m");
}

TEST(MeasurementCsvErrors, OverflowAfterConversion) {
  MeasurementCsvOptions o;
  o.width_m = 1e-3;
  EXPECT_EQ(ErrorOf("t_s,force_kN\n0,1\n1,1e306\n", o),
            "lab.csv:3: column 2 (force_kN): 1e+306 kN overflows after conversion");
}

TEST(MeasurementCsvErrors, MissingFile) {
  try {
    ReadMeasurementCsv("/nonexistent/lab.csv", {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/lab.csv: cannot open measurement file");
  }
}

}  // namespace
}  // namespace impactfit::data
