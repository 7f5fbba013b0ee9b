// Export writers: time-series CSV, LAMMPS data (atom_style sphere), legacy
// VTK POLYDATA, and the campaign index.
#include "impactfit/data/particle_export.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "impactfit/core/error.h"
#include "impactfit/data/campaign_index.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> Lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

class ExportTest : public test_support::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    rows_.positions_m = {{-1.0, 0.5, 0.25}, {-0.5, 0.75, 0.125}};
    rows_.radii_m = {0.1, 0.05};
    rows_.velocities_m_per_s = {{8.0, 0.0, 0.0}, {8.0, 0.5, -1.0}};
  }
  ParticleRows rows_;
};

TEST_F(ExportTest, CsvHasEveryChannelAndEveryComponent) {
  TimeSeries s;
  s.t_s = {0.0005, 0.0015};
  s.channels = {{"force_kN_per_m", "kN/m", 1, {1.5, 2.25}, ""},
                {"obstacle_force_N", "N", 3, {1, 2, 3, 4, 5, 6}, ""},
                {"coordination", "1", 1, {0.0, 3.5}, ""},
                {"pair", "m", 2, {7, 8, 9, 10}, ""}};
  WriteTimeSeriesCsv(dir_ / "s.csv", s);
  const auto l = Lines(dir_ / "s.csv");
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0],
            "t_s,force_kN_per_m,obstacle_force_N_x,obstacle_force_N_y,obstacle_force_N_z,"
            "coordination,pair_0,pair_1");
  EXPECT_EQ(l[1], "0.0005,1.5,1,2,3,0,7,8");
  EXPECT_EQ(l[2], "0.0015,2.25,4,5,6,3.5,9,10");
}

TEST_F(ExportTest, LammpsDataSphereAtomsAndVelocities) {
  LammpsBox box{{-1.2, 0.0, 0.0}, {0.0, 1.6, 9.0}};
  WriteLammpsData(dir_ / "p.data", rows_, box, 2600.0, "T01");
  const auto l = Lines(dir_ / "p.data");
  ASSERT_EQ(l.size(), 18u);
  EXPECT_EQ(l[0], "LAMMPS data file (atom_style sphere, units si): T01");
  EXPECT_EQ(l[2], "2 atoms");
  EXPECT_EQ(l[3], "1 atom types");
  EXPECT_EQ(l[5], "-1.2 0 xlo xhi");
  EXPECT_EQ(l[6], "0 1.6 ylo yhi");
  EXPECT_EQ(l[7], "0 9 zlo zhi");
  EXPECT_EQ(l[9], "Atoms # sphere");
  EXPECT_EQ(l[11], "1 1 0.2 2600 -1 0.5 0.25");  // id type diameter density x y z
  EXPECT_EQ(l[12], "2 1 0.1 2600 -0.5 0.75 0.125");
  EXPECT_EQ(l[14], "Velocities");
  EXPECT_EQ(l[16], "1 8 0 0 0 0 0");  // id vx vy vz wx wy wz, as LAMMPS's read_data wants
  EXPECT_EQ(l[17], "2 8 0.5 -1 0 0 0");
  // A grain outside the box is refused, and nothing is written.
  box.hi_m[1] = 0.6;
  EXPECT_THROW(WriteLammpsData(dir_ / "q.data", rows_, box, 2600.0, "x"), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "q.data"));
}

TEST_F(ExportTest, VtkPolydataPointsRadiusVelocity) {
  WriteVtkParticles(dir_ / "p.vtk", rows_, "snap");
  const auto l = Lines(dir_ / "p.vtk");
  ASSERT_EQ(l.size(), 18u);
  EXPECT_EQ(l[0], "# vtk DataFile Version 3.0");
  EXPECT_EQ(l[1], "snap");
  EXPECT_EQ(l[2], "ASCII");
  EXPECT_EQ(l[3], "DATASET POLYDATA");
  EXPECT_EQ(l[4], "POINTS 2 double");
  EXPECT_EQ(l[5], "-1 0.5 0.25");
  EXPECT_EQ(l[7], "VERTICES 2 4");
  EXPECT_EQ(l[9], "1 1");
  EXPECT_EQ(l[10], "POINT_DATA 2");
  EXPECT_EQ(l[11], "SCALARS radius double 1");
  EXPECT_EQ(l[13], "0.1");
  EXPECT_EQ(l[15], "VECTORS velocity double");
  EXPECT_EQ(l[17], "8 0.5 -1");
  rows_.radii_m.pop_back();
  EXPECT_THROW(WriteVtkParticles(dir_ / "bad.vtk", rows_, "x"), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "bad.vtk"));
}

TEST_F(ExportTest, CampaignIndexRows) {
  CampaignIndexRow a;
  a.inputs = {"C22", "B", 3, 60, 60, 0.45, 8, "T01"};
  a.status = "done";
  a.wall_s = 7.5;
  a.f_max_kN_per_m = 1234.5;
  a.f_res_kN_per_m = 400;
  a.file = "C22.h5";
  CampaignIndexRow b;
  b.inputs = {"C01", "A", 2, 40, 60, 0.45, 2, ""};
  b.status = "failed, twice";
  b.file = "C01.h5";
  WriteCampaignIndex(dir_ / "index.csv", {a, b});
  const auto l = Lines(dir_ / "index.csv");
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0], kCampaignIndexHeader);
  EXPECT_EQ(l[1], "C22,T01,3,60,8,0.45,60,done,7.5,1234.5,400,C22.h5");
  EXPECT_EQ(l[2], "C01,,2,40,2,0.45,60,\"failed, twice\",,,,C01.h5");
}

}  // namespace
}  // namespace impactfit::data
