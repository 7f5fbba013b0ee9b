// Files that are HDF5 but not (or not quite) ImpactFit datasets, crafted
// with the HDF5 C API directly (only this test and data/src use it).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdint>

#include "impactfit/core/error.h"
#include "impactfit/data/dataset.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

class ForeignFileTest : public test_support::TempDirTest {
 protected:
  void SetUp() override {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    TempDirTest::SetUp();
  }
  fs::path Written() {
    Dataset ds;
    ds.id = "x";
    ds.inputs = {3.0, 60.0, 8.0, 0.45, 60.0, std::nullopt, std::nullopt, 2600.0};
    ds.series.t_s = {0.0, 0.001};
    ds.series.channels = {{kForceChannel, "kN/m", 1, {1.0, 2.0}, ""}};
    const fs::path p = dir_ / "run.h5";
    WriteDataset(p, ds);
    return p;
  }
  static std::string ErrorOf(const fs::path& p) {
    try {
      ReadDataset(p);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  }
};

TEST_F(ForeignFileTest, HdfFileOfAnotherProgram) {
  const fs::path p = dir_ / "other.h5";
  const hid_t f = H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t g = H5Gcreate2(f, "entry", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Gclose(g);
  H5Fclose(f);
  EXPECT_EQ(ErrorOf(p),
            p.string() + ": not an ImpactFit dataset (HDF5 path / has no attribute schema)");
}

TEST_F(ForeignFileTest, NewerSchemaVersion) {
  const fs::path p = Written();
  const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t a = H5Aopen(f, "schema_version", H5P_DEFAULT);
  const std::int64_t two = 2;
  ASSERT_GE(H5Awrite(a, H5T_NATIVE_INT64, &two), 0);
  H5Aclose(a);
  H5Fclose(f);
  EXPECT_EQ(ErrorOf(p), p.string() +
                            ": dataset schema version 2 is newer than this tool reads (1); update "
                            "ImpactFit");
}

TEST_F(ForeignFileTest, MissingPartNamesTheHdf5Path) {
  const fs::path p = Written();
  const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  ASSERT_GE(H5Ldelete(f, "/time_series/t_s", H5P_DEFAULT), 0);
  H5Fclose(f);
  EXPECT_EQ(ErrorOf(p), p.string() + ": HDF5 path /time_series/t_s: missing dataset");
}

TEST_F(ForeignFileTest, ArrayWithoutUnitIsRejected) {
  const fs::path p = Written();
  const hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, "/time_series/force_kN_per_m", H5P_DEFAULT);
  ASSERT_GE(H5Adelete(d, "unit"), 0);
  H5Dclose(d);
  H5Fclose(f);
  EXPECT_EQ(ErrorOf(p),
            p.string() + ": HDF5 path /time_series/force_kN_per_m: missing attribute unit");
}

}  // namespace
}  // namespace impactfit::data
