#include "impactfit/fit/signal.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "impactfit/core/error.h"

namespace impactfit::fit {
namespace {
using ::testing::DoubleNear;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kPi = std::numbers::pi;

std::vector<double> Sine(double f_Hz, double fs_Hz, std::size_t n, double phase = 0.0) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i)
    x[i] = std::sin(2.0 * kPi * f_Hz * static_cast<double>(i) / fs_Hz + phase);
  return x;
}

// Amplitude and phase of the f-component over [begin, end) (a whole number
// of periods), by projection on sin and cos.
struct Component {
  double amplitude, phase_rad;
};
Component Project(const std::vector<double>& x, double f_Hz, double fs_Hz, std::size_t begin,
                  std::size_t end) {
  double s = 0, c = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const double w = 2.0 * kPi * f_Hz * static_cast<double>(i) / fs_Hz;
    s += x[i] * std::sin(w);
    c += x[i] * std::cos(w);
  }
  const double n = static_cast<double>(end - begin);
  return {2.0 * std::hypot(s, c) / n, std::atan2(c, s)};
}

TEST(ButterworthTest, SineAboveCutoffIsAttenuatedByTheSquaredGain) {
  const double fs = 1000, fc = 50, f = 80;
  const int order = 4;
  const auto y = LowPassZeroPhase(Sine(f, fs, 4000), 1.0 / fs, fc, order);
  // 2000 samples = 160 periods of 80 Hz, far from both ends.
  const Component out = Project(y, f, fs, 1000, 3000);
  const double expected = ZeroPhaseButterworthGain(order, fc, fs, f);
  // G = 1/(1 + (tan(0.08 pi)/tan(0.05 pi))^8) = 0.0205361 (python3 -c "import math;
  // r=math.tan(math.pi*0.08)/math.tan(math.pi*0.05); print(1/(1+r**8))").
  EXPECT_NEAR(expected, 0.0205361, 1e-7);
  EXPECT_NEAR(out.amplitude, expected, 1e-4 * expected);
  EXPECT_NEAR(out.phase_rad, 0.0, 1e-6);
}

TEST(ButterworthTest, GainIsOneHalfAtTheCutoffForEveryOrder) {
  const double fs = 2000, fc = 100;
  for (const int order : {1, 2, 3, 5, 8}) {
    const auto y = LowPassZeroPhase(Sine(fc, fs, 8000), 1.0 / fs, fc, order);
    const Component out = Project(y, fc, fs, 2000, 6000);
    EXPECT_NEAR(out.amplitude, 0.5, 1e-4) << "order " << order;
    EXPECT_NEAR(out.phase_rad, 0.0, 1e-6) << "order " << order;
  }
}

TEST(ButterworthTest, SlowSineKeepsItsPhaseAndAmplitude) {
  const double fs = 1000, fc = 50, f = 5;
  const auto x = Sine(f, fs, 3000, 0.3);
  const auto y = LowPassZeroPhase(x, 1.0 / fs, fc, 4);
  const Component in = Project(x, f, fs, 1000, 2000);
  const Component out = Project(y, f, fs, 1000, 2000);
  EXPECT_NEAR(out.phase_rad - in.phase_rad, 0.0, 1e-6);  // no time shift
  EXPECT_NEAR(out.amplitude, ZeroPhaseButterworthGain(4, fc, fs, f), 1e-6);
  EXPECT_NEAR(out.amplitude, 1.0, 1e-6);
}

TEST(ButterworthTest, ConstantAndRampPassUnchanged) {
  const std::vector<double> c(500, 3.25);
  for (const double v : LowPassZeroPhase(c, 1e-3, 20, 6)) EXPECT_NEAR(v, 3.25, 1e-9);
  std::vector<double> ramp(500);
  for (std::size_t i = 0; i < ramp.size(); ++i) ramp[i] = 0.01 * static_cast<double>(i);
  const auto y = LowPassZeroPhase(ramp, 1e-3, 20, 2);
  // Odd reflection keeps a ramp a ramp; the sections start from a constant
  // steady state, so a small transient (< 1e-3 of a 5-unit ramp) is left at
  // the very ends, and none in the middle.
  EXPECT_NEAR(y.front(), 0.0, 1e-3);
  EXPECT_NEAR(y[250], 2.5, 1e-9);
  EXPECT_NEAR(y.back(), 4.99, 1e-3);
}

TEST(ButterworthTest, SecondOrderDesignMatchesScipy) {
  // scipy.signal.butter(2, 0.1) (cut-off at 0.1 of Nyquist = 50 Hz at 1 kHz):
  // b = [0.02008337, 0.04016673, 0.02008337], a = [1, -1.56101808, 0.64135154].
  const auto s = DesignButterworthLowPass(2, 50, 1000);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s[0].b0, 0.02008337, 1e-8);
  EXPECT_NEAR(s[0].b1, 0.04016673, 1e-8);
  EXPECT_NEAR(s[0].b2, 0.02008337, 1e-8);
  EXPECT_NEAR(s[0].a1, -1.56101808, 1e-8);
  EXPECT_NEAR(s[0].a2, 0.64135154, 1e-8);
}

TEST(ButterworthTest, DesignHasUnitDcGainAndRejectsBadSettings) {
  for (const int order : {1, 4, 7}) {
    const auto sections = DesignButterworthLowPass(order, 30, 1000);
    EXPECT_EQ(sections.size(), static_cast<std::size_t>((order + 1) / 2));
    double dc = 1;
    for (const Biquad& s : sections) dc *= (s.b0 + s.b1 + s.b2) / (1 + s.a1 + s.a2);
    EXPECT_NEAR(dc, 1.0, 1e-12);
  }
  try {
    DesignButterworthLowPass(0, 600, 1000);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("lowpass order = 0; must be in 1..10"));
    EXPECT_THAT(e.what(), HasSubstr("lowpass cutoff = 600 Hz; must be in (0, 500)"));
  }
}

TEST(BaselineTest, MeanAndSampleSigmaOfThePreImpactWindow) {
  const std::vector<double> t = {0, 1, 2, 3, 4, 5};
  const std::vector<double> x = {1, 2, 3, 4, 100, 100};
  const BaselineStats b = MeasureBaseline(t, x, 4.0);
  EXPECT_EQ(b.samples, 4u);
  EXPECT_DOUBLE_EQ(b.mean, 2.5);
  EXPECT_NEAR(b.sigma, std::sqrt(5.0 / 3.0), 1e-12);
  try {
    MeasureBaseline(t, x, 0.5);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("baseline window t < 0.5 s holds 1 samples; must hold at least 2"));
  }
}

TEST(OnsetTest, FindsTheStepAndIgnoresASingleSpike) {
  // 1 kHz; baseline 0.2 +- 0.05 until 0.15 s, then a step to 10.
  std::mt19937 rng(2024);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<double> t, x;
  for (int i = 0; i < 400; ++i) {
    t.push_back(1e-3 * i);
    x.push_back((i >= 150 ? 10.0 : 0.2) + noise(rng));
  }
  x[120] = 5.0;  // one-sample spike, far above 5 sigma
  const BaselineStats b = MeasureBaseline(t, x, 0.1);
  EXPECT_NEAR(b.mean, 0.2, 0.02);
  EXPECT_NEAR(b.sigma, 0.05, 0.01);
  const auto onset = DetectOnset(x, b, b.samples, 5.0, 5);
  ASSERT_TRUE(onset.has_value());
  EXPECT_EQ(*onset, 150u);
  EXPECT_DOUBLE_EQ(t[*onset], 0.15);
  // Without the sustain requirement the spike wins.
  EXPECT_EQ(DetectOnset(x, b, b.samples, 5.0, 1), std::optional<std::size_t>(120));
  // No step: no onset.
  std::vector<double> flat(x.begin(), x.begin() + 150);
  flat[120] = 0.2;
  EXPECT_FALSE(DetectOnset(flat, b, b.samples, 5.0, 5).has_value());
}

TEST(ResampleTest, UniformGridAndLinearInterpolation) {
  EXPECT_THAT(UniformTimes(0.0, 1.0, 0.25), ElementsAre(0.0, 0.25, 0.5, 0.75, 1.0));
  EXPECT_EQ(UniformTimes(0.0, 0.3, 0.1).size(), 4u);  // 0.3/0.1 = 2.9999999999999996
  const std::vector<double> t = {0.0, 0.1, 0.3, 0.4};
  const std::vector<double> x = {0.0, 1.0, 3.0, 2.0};
  EXPECT_THAT(InterpolateLinear(t, x, {0.0, 0.05, 0.2, 0.35, 0.4}),
              ElementsAre(0.0, DoubleNear(0.5, 1e-12), DoubleNear(2.0, 1e-12),
                          DoubleNear(2.5, 1e-12), 2.0));
  const std::vector<double> v = {0, 10, 1, 11, 3, 13, 2, 12};  // two components
  EXPECT_THAT(InterpolateLinear(t, v, {0.2}, 2),
              ElementsAre(DoubleNear(2.0, 1e-12), DoubleNear(12.0, 1e-12)));
  EXPECT_FALSE(UniformStep(t).has_value());
  ASSERT_TRUE(UniformStep({0.0, 0.001, 0.002, 0.003}).has_value());
  EXPECT_NEAR(*UniformStep({0.0, 0.001, 0.002, 0.003}), 0.001, 1e-15);
  EXPECT_THROW(UniformTimes(0.0, 1.0, 0.0), InputError);
}

}  // namespace
}  // namespace impactfit::fit
