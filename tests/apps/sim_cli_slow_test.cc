// End-to-end runs of `simulate`, `export` and `campaign` on tiny scenes
// (h0 = 1 m, L = 3 m, D = 0.15 m: ~650 grains, 20-30 ms of impact). Slow
// (several seconds in all).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cli_fixture.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/features_csv.h"
#include "impactfit/data/wave_speed_file.h"

namespace impactfit::testing_cli {
namespace {

const std::string kTiny =
    "--h0 1 --alpha0 60 --u0 4 --n0 0.45 --L 3 --D 0.15 --t-end 0.03 --threads 1 --quiet";

std::vector<std::string> Lines(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

class SimRun : public CliFixture {};

TEST_F(SimRun, JsonKeysDatasetAndDeterminism) {
  const std::string a = (dir_ / "a.h5").string(), b = (dir_ / "b.h5").string();
  const Result r = Run("simulate " + kTiny + " --json -o " + a);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // --quiet
  const auto j = nlohmann::json::parse(r.out);
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  EXPECT_EQ(keys, (std::set<std::string>{"particles", "steps", "dt_s", "wall_s",
                                         "ns_per_particle_step", "threads", "stop_reason",
                                         "f_max_kN_per_m", "t_max_s", "f_res_kN_per_m", "h_res_m",
                                         "porosity", "energy_audit_error", "pack_s", "step_s",
                                         "step_ns_per_particle_step"}));
  // The packing and the stepping timed apart: their sum is wall_s, and the
  // ns per particle-step are the stepping's alone.
  EXPECT_GT(j["pack_s"].get<double>(), 0.0);
  EXPECT_GT(j["step_s"].get<double>(), 0.0);
  EXPECT_NEAR(j["pack_s"].get<double>() + j["step_s"].get<double>(), j["wall_s"].get<double>(),
              1e-9 * j["wall_s"].get<double>());
  EXPECT_DOUBLE_EQ(j["step_ns_per_particle_step"].get<double>(),
                   1e9 * j["step_s"].get<double>() /
                       (j["particles"].get<double>() * j["steps"].get<double>()));
  EXPECT_EQ(j["step_ns_per_particle_step"], j["ns_per_particle_step"]);
  EXPECT_EQ(j["stop_reason"], "time limit");
  EXPECT_EQ(j["threads"], 1);
  EXPECT_GT(j["particles"].get<int>(), 500);
  EXPECT_NEAR(j["porosity"].get<double>(), 0.45, 0.003);
  EXPECT_NEAR(j["steps"].get<double>() * j["dt_s"].get<double>(), 0.03, j["dt_s"].get<double>());
  EXPECT_GT(j["f_max_kN_per_m"].get<double>(), 0.0);
  EXPECT_LT(j["energy_audit_error"].get<double>(), 0.05);

  const data::Dataset ds = data::ReadDataset(a);
  EXPECT_EQ(ds.stop_reason, "time limit");
  EXPECT_EQ(ds.packing->radii_m.size(), j["particles"].get<std::size_t>());
  EXPECT_EQ(std::get<double>(ds.config.at("D_m")), 0.15);
  EXPECT_EQ(std::get<std::string>(ds.config.at("D_source")), "--D");
  EXPECT_EQ(std::get<double>(ds.config.at("end_time_s")), 0.03);
  EXPECT_EQ(*ds.h_res_m, j["h_res_m"].get<double>());

  // Same seed: the same time series, bitwise (compared through the CSV export).
  ASSERT_EQ(Run("simulate " + kTiny + " -o " + b).code, 0);
  ASSERT_EQ(Run("export " + a + " -o " + (dir_ / "a.csv").string()).code, 0);
  ASSERT_EQ(Run("export " + b + " -o " + (dir_ / "b.csv").string()).code, 0);
  EXPECT_EQ(Slurp(dir_ / "a.csv"), Slurp(dir_ / "b.csv"));
  // Another seed: another packing, another series.
  ASSERT_EQ(Run("simulate " + kTiny + " --seed 2 -o " + b).code, 0);
  ASSERT_EQ(Run("export " + b + " -o " + (dir_ / "b.csv").string()).code, 0);
  EXPECT_NE(Slurp(dir_ / "a.csv"), Slurp(dir_ / "b.csv"));
}

TEST_F(SimRun, ExportFormatsAndSnapshots) {
  const std::string run = (dir_ / "run.h5").string();
  const Result r = Run("simulate " + kTiny + " --snapshots 0.01 -o " + run);
  ASSERT_EQ(r.code, 0) << r.err;
  for (int k = 0; k <= 3; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "run_snap_%04d.vtk", k);
    EXPECT_TRUE(fs::exists(dir_ / name)) << name;
  }
  EXPECT_FALSE(fs::exists(dir_ / "run_snap_0004.vtk"));
  const data::Dataset ds = data::ReadDataset(run);
  const std::size_t n = ds.packing->radii_m.size();

  // csv (default format, default name RUN.csv): header + one row per sample.
  ASSERT_EQ(Run("export " + run).code, 0);
  const auto csv = Lines(Slurp(dir_ / "run.csv"));
  ASSERT_EQ(csv.size(), ds.series.t_s.size() + 1);
  EXPECT_EQ(csv[0],
            "t_s,force_kN_per_m,contact_height_m,coordination,kinetic_energy_J,"
            "energy_audit_error,obstacle_force_N_x,obstacle_force_N_y,obstacle_force_N_z,"
            "base_force_N_x,base_force_N_y,base_force_N_z");

  ASSERT_EQ(Run("export " + run + " --format lammps-data").code, 0);
  const auto lmp = Lines(Slurp(dir_ / "run.data"));
  ASSERT_GT(lmp.size(), 2 * n);
  EXPECT_EQ(lmp[2], std::to_string(n) + " atoms");
  EXPECT_EQ(lmp[9], "Atoms # sphere");
  EXPECT_EQ(lmp[7].substr(lmp[7].size() - 7), "zlo zhi");
  EXPECT_EQ(lmp[7].rfind("0 9 ", 0), 0u);  // base to the obstacle top H = 9 m
  EXPECT_EQ(lmp[6], "0 1.2 ylo yhi");       // b = 8 D
  EXPECT_EQ(lmp[11 + n + 1], "Velocities");
  EXPECT_EQ(lmp.size(), 11 + n + 3 + n);
  EXPECT_EQ(lmp[11 + n + 3].substr(0, 6), "1 4 0 ");  // id vx vy vz wx wy wz: u0 = 4 m/s

  ASSERT_EQ(Run("export " + run + " --format vtk -o " + (dir_ / "p.vtk").string()).code, 0);
  const auto vtk = Lines(Slurp(dir_ / "p.vtk"));
  EXPECT_EQ(vtk[4], "POINTS " + std::to_string(n) + " double");
  EXPECT_EQ(vtk[5 + n], "VERTICES " + std::to_string(n) + " " + std::to_string(2 * n));
  EXPECT_EQ(vtk.size(), 5 + n + 1 + n + 3 + n + 1 + n);
  // The first snapshot is the initial packing itself.
  EXPECT_EQ(Lines(Slurp(dir_ / "run_snap_0000.vtk")).size(), vtk.size());

  // The final state: as many grains, other positions, stamped with the run's end.
  ASSERT_TRUE(ds.final_state.has_value());
  EXPECT_EQ(ds.final_state->radii_m, ds.packing->radii_m);
  EXPECT_NE(ds.final_state->positions_m, ds.packing->positions_m);
  EXPECT_GT(ds.final_state->time_s, 0.0);
  ASSERT_EQ(Run("export " + run + " --format vtk --state final -o " + (dir_ / "f.vtk").string())
                .code,
            0);
  const auto fvtk = Lines(Slurp(dir_ / "f.vtk"));
  EXPECT_EQ(fvtk.size(), vtk.size());
  EXPECT_NE(fvtk[1].find("final state (t = "), std::string::npos) << fvtk[1];
  EXPECT_NE(fvtk[5], vtk[5]);  // the first grain has moved
  ASSERT_EQ(Run("export " + run + " --format lammps-data --state final -o " +
                (dir_ / "f.data").string())
                .code,
            0);
  EXPECT_EQ(Lines(Slurp(dir_ / "f.data"))[2], std::to_string(n) + " atoms");
  const Result bad_state = Run("export " + run + " --format vtk --state last");
  EXPECT_EQ(bad_state.code, 2);
  EXPECT_NE(bad_state.err.find("--state = 'last'; must be initial or final"), std::string::npos);

  const Result bad = Run("export " + run + " --format xyz");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--format = 'xyz'; must be csv, lammps-data or vtk"), std::string::npos);
}

TEST_F(SimRun, CampaignIndexAndResume) {
  std::ofstream(dir_ / "c.csv") << "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\n"
                                   "X1,A,1,60,3,0.45,4,T01\n"
                                   "X2,A,1,90,3,0.45,2,\n"
                                   "X3,A,1,60,3,0.5,4,\n";
  const fs::path out = dir_ / "out";
  const std::string cmd = "campaign " + (dir_ / "c.csv").string() +
                          " --D 0.15 --t-end 0.02 --jobs 2 --um 150 -o " + out.string();
  const Result r = Run(cmd);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("3 cases, 0 already complete, 3 to run"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 job(s) x 1 thread(s)"), std::string::npos) << r.out;
  for (const char* id : {"X1", "X2", "X3"}) {
    EXPECT_NE(r.out.find(std::string("] ") + id), std::string::npos) << r.out;
    EXPECT_TRUE(data::IsCompleteDataset(out / (std::string(id) + ".h5")));
  }
  auto index = Lines(Slurp(out / "index.csv"));
  ASSERT_EQ(index.size(), 4u);
  EXPECT_EQ(index[0],
            "id,tag,h0_m,alpha0_deg,u0_m_per_s,n0,L_m,status,wall_s,f_max_kN_per_m,"
            "f_res_kN_per_m,file");
  EXPECT_EQ(index[1].rfind("X1,T01,1,60,4,0.45,3,done,", 0), 0u) << index[1];
  EXPECT_EQ(index[2].rfind("X2,,1,90,2,0.45,3,done,", 0), 0u) << index[2];
  EXPECT_EQ(index[3].substr(index[3].size() - 6), ",X3.h5");
  const data::Dataset x1 = data::ReadDataset(out / "X1.h5");
  EXPECT_EQ(std::get<double>(x1.config.at("u_m_m_per_s")), 150.0);
  EXPECT_EQ(std::get<std::string>(x1.config.at("u_m_source")), "--um");
  EXPECT_FALSE(fs::exists(out / "wave_speed"));  // --um: no confined test
  EXPECT_NE(r.out.find("u_m = 150 m/s from --um for every case; no confined test"), std::string::npos)
      << r.out;
  EXPECT_EQ(std::get<std::string>(x1.config.at("case_tag")), "T01");

  // Kill-like damage: X2 lost, X3 half-written (no completeness mark: a
  // truncated copy), a stale temporary file of X3 and one of X1.
  const std::string x1_bytes = Slurp(out / "X1.h5");
  fs::remove(out / "X2.h5");
  {
    const std::string full = Slurp(out / "X3.h5");
    std::ofstream(out / "X3.h5", std::ios::binary | std::ios::trunc) << full.substr(0, full.size() / 2);
    std::ofstream(out / ".X3.h5.tmp.12345.0", std::ios::binary) << full.substr(0, full.size() / 3);
    std::ofstream(out / ".X1.h5.tmp.12345.1", std::ios::binary) << full.substr(0, 100);
  }
  EXPECT_FALSE(data::IsCompleteDataset(out / "X3.h5"));
  const Result again = Run(cmd + " --resume");
  ASSERT_EQ(again.code, 0) << again.err << again.out;
  EXPECT_NE(again.out.find("3 cases, 1 already complete, 2 to run"), std::string::npos)
      << again.out;
  EXPECT_EQ(again.out.find("] X1"), std::string::npos) << again.out;
  EXPECT_EQ(Slurp(out / "X1.h5"), x1_bytes);  // untouched
  EXPECT_TRUE(data::IsCompleteDataset(out / "X2.h5"));
  EXPECT_TRUE(data::IsCompleteDataset(out / "X3.h5"));
  EXPECT_FALSE(fs::exists(out / ".X3.h5.tmp.12345.0"));  // stale temp of a rerun case removed
  index = Lines(Slurp(out / "index.csv"));
  ASSERT_EQ(index.size(), 4u);
  EXPECT_EQ(index[1].rfind("X1,T01,1,60,4,0.45,3,complete,", 0), 0u) << index[1];
  EXPECT_EQ(index[2].rfind("X2,,1,90,2,0.45,3,done,", 0), 0u) << index[2];
  EXPECT_EQ(index[3].rfind("X3,,1,60,4,0.5,3,done,", 0), 0u) << index[3];
  // The resumed row keeps its numbers (wall_s, f_max, f_res read back from the file).
  EXPECT_EQ(index[1].find(",,"), std::string::npos) << index[1];

  // --cases picks by id or tag.
  const Result one = Run("campaign " + (dir_ / "c.csv").string() +
                         " --D 0.15 --t-end 0.01 --cases T01 -o " + (dir_ / "one").string());
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_TRUE(fs::exists(dir_ / "one" / "X1.h5"));
  EXPECT_FALSE(fs::exists(dir_ / "one" / "X2.h5"));
}

// Without --um, the confined test runs once per porosity (at
// the campaign's preset) and its impulse u_m reaches every case's config and
// `extract`'s features (the u_m the u_r law fit uses). Two porosities, so a
// case given the other porosity's u_m would fail. ~10 s (two quick confined
// tests of ~4,800 grains, two tiny impacts).
TEST_F(SimRun, CampaignConfinedTestPerPorosityFeedsUm) {
  std::ofstream(dir_ / "c.csv") << "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\n"
                                   "S1,A,1,60,3,0.45,4,\n"
                                   "S2,A,1,60,6,0.5,4,\n";
  const fs::path out = dir_ / "out";
  const std::string cmd = "campaign " + (dir_ / "c.csv").string() +
                          " --preset quick --t-end 0.05 --threads 1 --jobs 1 -o " + out.string();
  const Result r = Run(cmd);
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("confined tests (preset quick): 2 porosities, 0 already complete, 2 to run"),
            std::string::npos)
      << r.out;
  const auto lines = Lines(r.out);
  // One summary line per confined test, before the cases; then the larger
  // case (S2, L = 6 m) first although it comes second in the file.
  std::vector<std::string> order;
  for (const auto& l : lines)
    if (l.rfind("[", 0) == 0) order.push_back(l.substr(l.find("] ") + 2, 24));
  ASSERT_EQ(order.size(), 4u) << r.out;
  EXPECT_EQ(order[0].rfind("confined test n0 = 0.45:", 0), 0u) << order[0];
  EXPECT_EQ(order[1].rfind("confined test n0 = 0.5: ", 0), 0u) << order[1];
  EXPECT_EQ(order[2].rfind("S2: done", 0), 0u) << order[2];
  EXPECT_EQ(order[3].rfind("S1: done", 0), 0u) << order[3];

  const data::WaveSpeedResult w45 = data::ReadWaveSpeedResult(out / "wave_speed" / "n0_0.45.json");
  const data::WaveSpeedResult w50 = data::ReadWaveSpeedResult(out / "wave_speed" / "n0_0.5.json");
  EXPECT_EQ(w45.preset, "quick");
  EXPECT_EQ(w45.n0, 0.45);
  EXPECT_EQ(std::get<double>(w45.config.at("D_m")), 0.3);  // the confined test's quick preset
  EXPECT_EQ(std::get<std::string>(w45.config.at("material.stiffness_rule")), "series");
  EXPECT_GT(w45.um_front_m_per_s, 0.0);
  EXPECT_GT(w45.um_impulse_std_error_m_per_s, 0.0);
  EXPECT_NE(w45.um_impulse_m_per_s, w50.um_impulse_m_per_s);
  const auto wave_index = Lines(Slurp(out / "wave_speed" / "index.csv"));
  ASSERT_EQ(wave_index.size(), 3u);
  EXPECT_EQ(wave_index[0].rfind("n0,preset,status,um_impulse_m_per_s,", 0), 0u);
  EXPECT_EQ(wave_index[1].rfind("0.45,quick,done,", 0), 0u) << wave_index[1];
  EXPECT_EQ(wave_index[2].substr(wave_index[2].size() - 12), ",n0_0.5.json");

  const data::Dataset s1 = data::ReadDataset(out / "S1.h5"), s2 = data::ReadDataset(out / "S2.h5");
  EXPECT_EQ(std::get<double>(s1.config.at("u_m_m_per_s")), w45.um_impulse_m_per_s);
  EXPECT_EQ(std::get<double>(s2.config.at("u_m_m_per_s")), w50.um_impulse_m_per_s);
  EXPECT_EQ(std::get<std::string>(s1.config.at("u_m_source")),
            "confined test n0=0.45 (impulse), preset quick, wave_speed/n0_0.45.json");

  // `extract` takes u_m from the dataset config: the value the u_r law fit uses.
  const Result ex = Run("extract " + (out / "S1.h5").string() + " " + (out / "S2.h5").string() +
                        " -o " + (dir_ / "features.csv").string());
  ASSERT_EQ(ex.code, 0) << ex.err;
  const auto features = data::ReadFeaturesCsv(dir_ / "features.csv");
  ASSERT_EQ(features.size(), 2u);
  EXPECT_EQ(features[0].id, "S1");
  EXPECT_DOUBLE_EQ(features[0].u_m_m_per_s, w45.um_impulse_m_per_s);
  EXPECT_DOUBLE_EQ(features[1].u_m_m_per_s, w50.um_impulse_m_per_s);

  // --resume reuses the complete confined tests (files untouched) and gives
  // the rerun case the stored u_m.
  const std::string w45_bytes = Slurp(out / "wave_speed" / "n0_0.45.json");
  fs::remove(out / "S1.h5");
  const Result again = Run(cmd + " --resume");
  ASSERT_EQ(again.code, 0) << again.err << again.out;
  EXPECT_NE(again.out.find("2 porosities, 2 already complete, 0 to run"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("2 cases, 1 already complete, 1 to run"), std::string::npos) << again.out;
  EXPECT_EQ(again.out.find("] confined test"), std::string::npos) << again.out;
  EXPECT_EQ(Slurp(out / "wave_speed" / "n0_0.45.json"), w45_bytes);
  EXPECT_EQ(std::get<double>(data::ReadDataset(out / "S1.h5").config.at("u_m_m_per_s")),
            w45.um_impulse_m_per_s);
  EXPECT_NE(Slurp(out / "wave_speed" / "index.csv").find("0.45,quick,complete,"), std::string::npos);

  // Another seed: --resume refuses the finished cases made with seed 1;
  // --force-resume keeps them, and the confined tests (other settings) run again.
  const Result refused = Run(cmd + " --resume --seed 2");
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_NE(refused.err.find("--seed = 1 in"), std::string::npos) << refused.err;
  const Result seed2 = Run(cmd + " --force-resume --seed 2");
  ASSERT_EQ(seed2.code, 0) << seed2.err << seed2.out;
  EXPECT_NE(seed2.out.find("2 porosities, 0 already complete, 2 to run"), std::string::npos) << seed2.out;
}

}  // namespace
}  // namespace impactfit::testing_cli
