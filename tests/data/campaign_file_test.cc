#include "impactfit/data/campaign_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "impactfit/core/error.h"
#include "impactfit/data/paths.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {

// The campaign design of docs/model.md §8: A 64 (4x4x4 factorial at n0 0.45,
// L 60), B 4, C 3, D 9; Table 3's 19 tests tagged T01..T19.
TEST(Campaign, Paper80MatchesTheDesign) {
  const auto cases = ReadCampaign(DefaultCampaignPath());
  ASSERT_EQ(cases.size(), 80u);
  std::map<std::string, int> groups;
  std::set<std::string> tags;
  for (const auto& c : cases) {
    ++groups[c.group];
    if (!c.tag.empty()) tags.insert(c.tag);
  }
  EXPECT_EQ(groups["A"], 64);
  EXPECT_EQ(groups["B"], 4);
  EXPECT_EQ(groups["C"], 3);
  EXPECT_EQ(groups["D"], 9);
  EXPECT_EQ(tags.size(), 19u);
  const CampaignCase& t01 = FindCase(cases, "T01", DefaultCampaignPath());
  EXPECT_EQ(t01.h0_m, 3);
  EXPECT_EQ(t01.alpha0_deg, 60);
  EXPECT_EQ(t01.L_m, 60);
  EXPECT_EQ(t01.n0, 0.45);
  EXPECT_EQ(t01.u0_m_per_s, 8);
  // Table 3: T05 = (3, 90, 60, 0.45, 2), T14 = (3, 60, 15, 0.45, 8), T19 n0 = 0.55.
  const auto& t05 = FindCase(cases, "T05", DefaultCampaignPath());
  EXPECT_EQ(t05.alpha0_deg, 90);
  EXPECT_EQ(t05.u0_m_per_s, 2);
  EXPECT_EQ(FindCase(cases, "T14", DefaultCampaignPath()).L_m, 15);
  EXPECT_EQ(FindCase(cases, "T19", DefaultCampaignPath()).n0, 0.55);
  EXPECT_EQ(FindCase(cases, t01.id, DefaultCampaignPath()).tag, "T01");
}

TEST(Campaign, QuotedFieldsFollowRfc4180) {
  const test_support::TempDir dir;
  const auto p = dir / "campaign_quoted.csv";
  std::ofstream(p, std::ios::binary)
      << "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\r\n"
         "X1,\"A, upper\",3,\"60\",60,0.45,8,\"T01\"\r\n"
         "X2, \"B \"\"2\"\"\" ,3,90,60,0.45,8,\r\n";
  const auto cases = ReadCampaign(p);
  ASSERT_EQ(cases.size(), 2u);
  EXPECT_EQ(cases[0].group, "A, upper");
  EXPECT_EQ(cases[0].alpha0_deg, 60);
  EXPECT_EQ(cases[0].u0_m_per_s, 8);
  EXPECT_EQ(cases[0].tag, "T01");
  EXPECT_EQ(cases[1].group, "B \"2\"");
  EXPECT_EQ(cases[1].alpha0_deg, 90);
}

TEST(Campaign, ErrorsNameFileLineAndColumn) {
  const test_support::TempDir dir;
  const auto p = dir / "campaign_bad.csv";
  std::ofstream(p) << "\xEF\xBB\xBFid,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\r\n"
                      "# comment\r\n\r\nX1,A,3,60,60,0.45,8,\r\nX2,A,3,sixty,60,0.45,8,\r\n";
  try {
    ReadCampaign(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string() + ":5: column alpha0_deg: \"sixty\""),
              std::string::npos)
        << e.what();
  }
  std::ofstream(p) << "id,group,h0_m,alpha0_deg,n0,u0_m_per_s,tag\n";
  try {
    ReadCampaign(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing column \"L_m\""), std::string::npos);
  }
  EXPECT_THROW(FindCase(ReadCampaign(DefaultCampaignPath()), "T20", DefaultCampaignPath()),
               InputError);
  std::filesystem::remove(p);
}

}  // namespace
}  // namespace impactfit::data
