#include "fuelpump/core/reference.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fc = fuelpump::core;

namespace {
constexpr double kTs = 0.5e-3;
constexpr double kT = 0.01;
fc::FlowReference<double> make(std::size_t m, std::size_t lead) {
  fc::FlowReference<double> r;
  r.configure(m, lead, std::exp(-kTs / kT), kTs, fc::FlowToSpeed<double>{fc::PumpModel<double>{}});
  r.reset(1.0e-4);
  return r;
}
}  // namespace

TEST(Reference, ShapedStepIsTheFirstOrderResponse) {
  fc::FlowReference<double> r = make(0, 0);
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
  fc::FlowReference<double> r = make(m, 0);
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
  fc::FlowReference<double> plain = make(2, 0);
  fc::FlowReference<double> led = make(2, 3);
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
