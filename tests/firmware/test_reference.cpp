#include "fuelpump/core/reference.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fc = fuelpump::core;

namespace {
constexpr double kTs = 0.5e-3;
constexpr double kT = 0.01;
fc::FlowReference<double> make(std::size_t m, std::size_t lead, std::size_t horizon) {
  fc::FlowReference<double> r;
  r.configure(m, lead, std::exp(-kTs / kT), kTs, fc::FlowToSpeed<double>{fc::PumpModel<double>{}}, horizon);
  r.reset(1.0e-4);
  return r;
}
}  // namespace

TEST(Reference, ShapedStepIsTheFirstOrderResponse) {
  fc::FlowReference<double> r = make(0, 0, 0);
  const double q0 = 1.0e-4;
  const double q1 = 5.0e-4;
  // the raw demand steps at k = 0; shaped(k) = q1 - (q1 - q0) exp(-k Ts / T).
  // push() at tick k hands over the demand at k; shaped_now() is then shaped(k).
  for (int k = 0; k <= 100; ++k) {
    r.push(q1);
    const double expect = q1 - (q1 - q0) * std::exp(-k * kTs / kT);
    EXPECT_NEAR(r.shaped_now_m3_s(), expect, 1e-15) << k;
  }
}

TEST(Reference, PreviewWindowSeesTheStepAhead) {
  const std::size_t m = 4;
  fc::FlowReference<double> r = make(m, 0, m);
  r.push(5.0e-4);  // demand at k + M changes now
  fc::ReferenceWindow<double> w;
  r.window(w);
  ASSERT_EQ(w.steps, m);
  for (std::size_t j = 0; j < m; ++j) EXPECT_DOUBLE_EQ(w.flow_m3_s[j], 1.0e-4) << j;
  EXPECT_DOUBLE_EQ(w.flow_m3_s[m], 1.0e-4);  // shaped at k+M still reflects raw up to k+M-1
  for (int k = 0; k < 4; ++k) r.push(5.0e-4);
  r.window(w);
  EXPECT_GT(w.flow_m3_s[1], w.flow_m3_s[0]);
}

TEST(Reference, LeadShiftsTheWindowByWholeSamples) {
  fc::FlowReference<double> plain = make(2, 0, 2);
  fc::FlowReference<double> led = make(2, 3, 2);
  for (int k = 0; k < 10; ++k) {
    plain.push(5.0e-4);
    led.push(5.0e-4);
  }
  fc::ReferenceWindow<double> a;
  fc::ReferenceWindow<double> b;
  for (int k = 0; k < 3; ++k) plain.push(5.0e-4);
  plain.window(a);
  led.window(b);
  EXPECT_NEAR(b.flow_m3_s[0], a.flow_m3_s[0], 1e-15);
  EXPECT_NEAR(b.shaped_now_m3_s, a.shaped_now_m3_s - (a.shaped_now_m3_s - b.shaped_now_m3_s), 1e-15);
  EXPECT_LT(b.shaped_now_m3_s, b.flow_m3_s[0]);  // the led reference is ahead while rising
}

// Telemetry's ShapedFlow is "the reference now" (DBC): the shaped demand for
// time k, for every controller. PI and SMC preview nothing (they are fed the
// demand as it arrives, l_y ahead), yet their reference now must be PASMC's.
TEST(Reference, ShapedNowIsTheDemandForNowWhateverThePreview) {
  const std::size_t horizon = 4;
  fc::FlowReference<double> previewing = make(horizon, 0, horizon);  // PASMC
  fc::FlowReference<double> fed_ahead = make(0, 0, horizon);         // PI, SMC
  const double q0 = 1.0e-4;
  const double q1 = 5.0e-4;
  for (int k = 0; k <= 60; ++k) {
    // the demand for time k + horizon steps at k = 0, so the demand for now steps at k = horizon
    previewing.push(q1);
    fed_ahead.push(q1);
    const int since = k - static_cast<int>(horizon);
    const double expect = since < 0 ? q0 : q1 - (q1 - q0) * std::exp(-since * kTs / kT);
    EXPECT_NEAR(previewing.shaped_now_m3_s(), expect, 1e-15) << k;
    EXPECT_EQ(fed_ahead.shaped_now_m3_s(), previewing.shaped_now_m3_s()) << k;
    fc::ReferenceWindow<double> w;
    fed_ahead.window(w);
    EXPECT_EQ(w.shaped_now_m3_s, previewing.shaped_now_m3_s()) << k;
  }
}
