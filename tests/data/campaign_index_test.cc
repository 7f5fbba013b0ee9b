// The campaign index (data/campaign_index.h): written atomically and read
// back to the same rows (text quoted, unknown numbers empty, every status),
// malformed rows refused with the file, line, column and what is accepted.
#include "impactfit/data/campaign_index.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "impactfit/core/error.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

CampaignIndexRow Row(const std::string& id, const std::string& status) {
  CampaignIndexRow r;
  r.inputs.id = id;
  r.inputs.h0_m = 3;
  r.inputs.alpha0_deg = 60;
  r.inputs.u0_m_per_s = 8;
  r.inputs.n0 = 0.45;
  r.inputs.L_m = 60;
  r.status = status;
  r.file = id + ".h5";
  return r;
}

void ExpectSame(const CampaignIndexRow& a, const CampaignIndexRow& b) {
  EXPECT_EQ(b.inputs.id, a.inputs.id);
  EXPECT_EQ(b.inputs.tag, a.inputs.tag);
  EXPECT_EQ(b.inputs.h0_m, a.inputs.h0_m);
  EXPECT_EQ(b.inputs.alpha0_deg, a.inputs.alpha0_deg);
  EXPECT_EQ(b.inputs.u0_m_per_s, a.inputs.u0_m_per_s);
  EXPECT_EQ(b.inputs.n0, a.inputs.n0);
  EXPECT_EQ(b.inputs.L_m, a.inputs.L_m);
  EXPECT_EQ(b.status, a.status);
  EXPECT_EQ(b.wall_s, a.wall_s);
  EXPECT_EQ(b.f_max_kN_per_m, a.f_max_kN_per_m);
  EXPECT_EQ(b.f_res_kN_per_m, a.f_res_kN_per_m);
  EXPECT_EQ(b.file, a.file);
}

class CampaignIndex : public test_support::TempDirTest {
 protected:
  fs::path WriteText(const std::string& text) {
    const fs::path p = dir_ / ("i" + std::to_string(n_++) + ".csv");
    std::ofstream(p) << text;
    return p;
  }
  std::string Error(const std::string& text) {
    const fs::path p = WriteText(text);
    try {
      ReadCampaignIndex(p);
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(p.string() + ":", 0), 0u) << e.what();
      return e.what();
    }
    return "read";
  }
  static std::string Header() { return std::string(kCampaignIndexHeader) + "\n"; }
  static std::string Good() { return "C22,T01,3,60,8,0.45,60,done,7.5,1234.5,400,C22.h5\n"; }
  int n_ = 0;
};

TEST_F(CampaignIndex, RoundTripOfEveryStatusAndField) {
  std::vector<CampaignIndexRow> rows;
  for (const auto status : kCampaignIndexStatuses) rows.push_back(Row("C" + std::to_string(rows.size()), std::string(status)));
  rows[0].inputs.tag = "T01";
  rows[0].wall_s = 7.5;
  rows[0].f_max_kN_per_m = 1.0 / 3.0;  // all 17 digits must survive
  rows[0].f_res_kN_per_m = 400.125;
  rows[1].inputs.tag = "tag, with \"quotes\"";
  rows[1].file = "sub dir/C1, copy.h5";
  rows[1].inputs.h0_m = 0.1 + 0.2;
  rows[1].inputs.n0 = 0.45000000000000007;
  rows[2].wall_s = 0.0;  // zero is a value, not "unknown"
  rows[3].inputs.alpha0_deg = 90;
  rows[3].f_max_kN_per_m = -2.5e-7;
  const fs::path p = dir_ / "index.csv";
  WriteCampaignIndex(p, rows);
  const std::vector<CampaignIndexRow> back = ReadCampaignIndex(p);
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    SCOPED_TRACE(rows[i].status);
    ExpectSame(rows[i], back[i]);
  }
  EXPECT_FALSE(back[1].wall_s.has_value());
  ASSERT_TRUE(back[2].wall_s.has_value());
  EXPECT_EQ(*back[2].wall_s, 0.0);
}

TEST_F(CampaignIndex, RewritingReplacesTheWholeIndex) {
  const fs::path p = dir_ / "index.csv";
  WriteCampaignIndex(p, {Row("C1", "pending"), Row("C2", "pending"), Row("C3", "pending")});
  WriteCampaignIndex(p, {Row("C1", "done")});
  const auto back = ReadCampaignIndex(p);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].status, "done");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);  // no temporary
  // An empty index is the header alone.
  WriteCampaignIndex(p, {});
  EXPECT_TRUE(ReadCampaignIndex(p).empty());
  std::stringstream text;
  text << std::ifstream(p).rdbuf();
  EXPECT_EQ(text.str(), Header());
}

TEST_F(CampaignIndex, WriteIntoMissingFolderLeavesNothing) {
  EXPECT_THROW(WriteCampaignIndex(dir_ / "none" / "index.csv", {Row("C1", "done")}), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "none"));
}

TEST_F(CampaignIndex, GoodLinesRead) {
  EXPECT_EQ(Error(Header() + Good()), "read");
  EXPECT_EQ(Error(Header() + Good() + "\n"), "read");                    // blank line
  EXPECT_EQ(Error("\xEF\xBB\xBF" + Header() + "C1,,1,60,8,0.45,60,pending,,,,C1.h5\r\n"), "read");  // BOM, CRLF
}

TEST_F(CampaignIndex, MalformedFilesAreRefusedWithTheirPlace) {
  EXPECT_THAT(Error(""), HasSubstr(": empty campaign index (no header row)"));
  EXPECT_THAT(Error("id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\n"),
              HasSubstr(":1: not a campaign index header (expected " + std::string(kCampaignIndexHeader) + ")"));
  EXPECT_THAT(Error(Header() + Good() + "C23,T02,3,60,8,0.45,60,done,7.5,1234.5,400\n"),
              HasSubstr(":3: 11 cells; the header has 12"));
  EXPECT_THAT(Error(Header() + "C23,T02,3,60,8,0.45,60,done,7.5,1234.5,400,C23.h5,extra\n"),
              HasSubstr(":2: 13 cells; the header has 12"));
  EXPECT_THAT(Error(Header() + "C23,\"T02,3,60,8,0.45,60,done,7.5,1234.5,400,C23.h5\n"),
              HasSubstr(":2: unterminated or misplaced quote"));
  EXPECT_THAT(Error(Header() + "C23,\"T\"02,3,60,8,0.45,60,done,7.5,1234.5,400,C23.h5\n"),
              HasSubstr(":2: unterminated or misplaced quote"));
}

TEST_F(CampaignIndex, BadCellsNameTheColumnAndWhatItAccepts) {
  EXPECT_THAT(Error(Header() + "../x,,3,60,8,0.45,60,done,,,,x.h5\n"), HasSubstr(":2: column id = \"../x\": "));
  EXPECT_THAT(Error(Header() + "C1,,three,60,8,0.45,60,done,,,,C1.h5\n"),
              HasSubstr(":2: column h0_m: \"three\" is not a finite number"));
  EXPECT_THAT(Error(Header() + "C1,,3,,8,0.45,60,done,,,,C1.h5\n"),
              HasSubstr(":2: column alpha0_deg: empty; must be a finite number"));
  EXPECT_THAT(Error(Header() + "C1,,3,60,8,nan,60,done,,,,C1.h5\n"),
              HasSubstr(":2: column n0: \"nan\" is not a finite number"));
  EXPECT_THAT(Error(Header() + "C1,,3,60,8,0.45,inf,done,,,,C1.h5\n"),
              HasSubstr(":2: column L_m: \"inf\" is not a finite number"));
  EXPECT_THAT(Error(Header() + "C1,,3,60,8,0.45,60,done,7 s,,,C1.h5\n"),
              HasSubstr(":2: column wall_s: \"7 s\" is not a finite number (or empty when unknown)"));
  EXPECT_THAT(Error(Header() + "C1,,3,60,8,0.45,60,done,,1e999,,C1.h5\n"),
              HasSubstr(":2: column f_max_kN_per_m: \"1e999\" is not a finite number"));
  EXPECT_THAT(Error(Header() + "C1,,3,60,8,0.45,60,finished,,,,C1.h5\n"),
              HasSubstr(":2: column status = \"finished\": unknown status (expected one of done, complete, "
                        "failed, blow-up, pending, running)"));
  EXPECT_THAT(Error(Header() + "C1,,3,60,8,0.45,60,Done,,,,C1.h5\n"), HasSubstr("unknown status"));
}

}  // namespace
}  // namespace impactfit::data
