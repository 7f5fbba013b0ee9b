// Validation messages of the engine's configuration and inputs.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include "impactfit/dem/config.h"
#include "impactfit/dem/engine.h"
#include "impactfit/dem/packing.h"

namespace impactfit::dem {
namespace {

using ::testing::HasSubstr;

TEST(ConfigTest, DefaultsAreValid) {
  EXPECT_TRUE(EngineConfig{}.Validate().empty());
  EXPECT_TRUE(StopRules{}.Validate().empty());
}

TEST(ConfigTest, EveryViolationIsReportedWithFieldValueAndRule) {
  EngineConfig c;
  c.skin_m = -1.0;
  c.material.normal_restitution = 1.5;
  c.material.grain_friction = -0.1;
  c.max_overlap_fraction = 2.0;
  c.probes.coordination.push_back({"z", {0, 0, 0}, 0.0});
  const auto msgs = c.Validate().messages();
  ASSERT_EQ(msgs.size(), 5u);
  EXPECT_THAT(msgs, ::testing::Contains(HasSubstr("skin_m = -1; must be finite and > 0")));
  EXPECT_THAT(msgs, ::testing::Contains(
                        HasSubstr("material.normal_restitution = 1.5; must be in (0, 1]")));
  EXPECT_THAT(msgs, ::testing::Contains(HasSubstr("material.grain_friction = -0.1")));
  EXPECT_THAT(msgs, ::testing::Contains(HasSubstr("max_overlap_fraction = 2; must be in (0, 1)")));
  EXPECT_THAT(msgs, ::testing::Contains(HasSubstr("probes.coordination[0].radius_m = 0")));
}

TEST(ConfigTest, EngineRejectsBadParticlesAndWalls) {
  EngineConfig c;
  c.probes.contact_heights.push_back({"h", "nowhere"});
  std::vector<ParticleInit> p(1);
  p[0].radius_m = -0.1;
  std::vector<Wall> w = {PlaneWall("base", {0, 0, 0}, {0, 0, 0}, 0.3)};
  try {
    Engine e(c, p, w);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_THAT(m, HasSubstr("particles[0].radius_m = -0.1; must be finite and > 0"));
    EXPECT_THAT(m, HasSubstr("walls[0].normal = zero or non-finite"));
    EXPECT_THAT(m, HasSubstr("probes.contact_heights[0].wall = \"nowhere\"; must name one of the walls"));
  }
}

TEST(ConfigTest, StiffnessRuleNames) {
  EXPECT_EQ(StiffnessRuleFromString("series"), StiffnessRule::kSeries);
  EXPECT_EQ(StiffnessRuleFromString("mean"), StiffnessRule::kMean);
  EXPECT_EQ(StiffnessRuleFromString("constant"), StiffnessRule::kConstant);
  EXPECT_FALSE(StiffnessRuleFromString("harmonic").has_value());
  EXPECT_EQ(ToString(StiffnessRule::kMean), "mean");
}

TEST(PackingTest, BoxPackingIsContactFreeAtTheTargetPorosity) {
  BoxPackingConfig pc;
  pc.max_corner_m = {1.6, 1.6, 1.6};
  pc.porosity = 0.45;
  const Packing p = PackBox(pc);
  // N = (1-n)*V/(pi/6*E[D^3]); achieved porosity within sampling noise.
  EXPECT_NEAR(p.porosity, 0.45, 0.01);
  EXPECT_GT(p.radii_m.size(), 400u);
  EXPECT_GE(p.min_gap_m, 0.0);
  for (std::size_t i = 0; i < p.radii_m.size(); ++i) {
    EXPECT_GE(p.centres_m[i].z - p.radii_m[i], 0.0);
    EXPECT_LE(p.centres_m[i].x + p.radii_m[i], 1.6);
  }
}

TEST(PackingTest, RejectsTooDenseTargets) {
  BoxPackingConfig pc;
  pc.porosity = 0.3;
  EXPECT_THROW(PackBox(pc), InputError);
}

}  // namespace
}  // namespace impactfit::dem
