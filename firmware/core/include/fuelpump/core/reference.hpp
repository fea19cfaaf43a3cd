#pragma once
// The fuel command path: the engine controller sends the demanded flow l_y
// ahead; the firmware keeps the previewed samples, shapes them with the
// first-order filter 1/(T s + 1) of section 3 (exact at the slow rate for a
// command held between samples), and maps flow to speed through Eq.(11)-(12).
// Beyond the preview horizon the raw command is held at its last previewed
// value (the paper's Remark 1), which is what lets the reference lead the
// shaped command by the flowmeter lag.
#include <cstddef>

#include "fuelpump/core/flow_map.hpp"
#include "fuelpump/core/preview_gains.hpp"

namespace fuelpump::core {

inline constexpr std::size_t kMaxLeadSteps = 16;
inline constexpr std::size_t kWindow = kMaxPreviewSteps + 1;

template <typename T>
struct ReferenceWindow {
  std::size_t steps = 0;       // M: window holds k .. k+M
  T omega_rad_s[kWindow]{};    // speed reference (led), per slow sample
  T flow_m3_s[kWindow]{};      // shaped flow (led), per slow sample
  T shaped_now_m3_s{};         // shaped demand at time k, not led, for every controller (telemetry)
  T omega_dot_rad_s2{};        // d/dt of the led speed reference at k
  T omega_ddot_rad_s3{};       // d2/dt2 of the led speed reference at k
};

template <typename T>
class FlowReference {
 public:
  // filter_pole = exp(-Ts/T_shape) (the caller computes it: no exp in the core).
  // horizon_steps: how far ahead, in slow steps, the pushed demand lies (the
  // engine controller's l_y, for every controller); preview_steps: how much of
  // it the controller previews (PASMC: all of it; PI and SMC: none, they are fed
  // the demand as it arrives).
  void configure(std::size_t preview_steps, std::size_t lead_steps, T filter_pole, T slow_period_s,
                 const FlowToSpeed<T>& map, std::size_t horizon_steps) {
    m_ = preview_steps < kMaxPreviewSteps ? preview_steps : kMaxPreviewSteps;
    h_ = horizon_steps < kMaxPreviewSteps ? horizon_steps : kMaxPreviewSteps;
    lead_ = lead_steps < kMaxLeadSteps ? lead_steps : kMaxLeadSteps;
    a_ = filter_pole;
    ts_ = slow_period_s;
    map_ = map;
  }

  // Steady state at a constant flow.
  void reset(T flow_m3_s) {
    for (std::size_t j = 0; j < kWindow; ++j) raw_[j] = now_raw_[j] = flow_m3_s;
    shaped_ = shaped_now_ = flow_m3_s;
  }

  // Once per slow step: the newest previewed raw demand, for time k + M.
  // raw_[j] holds the raw demand at k + j for j = 0 .. M.
  void push(T raw_at_horizon_m3_s) {
    // advance the filter from k to k+1 with the raw demand held over [k, k+1)
    shaped_ = a_ * shaped_ + (T(1) - a_) * raw_[0];
    for (std::size_t j = 0; j < m_; ++j) raw_[j] = raw_[j + 1];
    raw_[m_] = raw_at_horizon_m3_s;
    // the same filter on the demand for time k (the reference now, whatever the controller)
    shaped_now_ = a_ * shaped_now_ + (T(1) - a_) * now_raw_[0];
    for (std::size_t j = 0; j < h_; ++j) now_raw_[j] = now_raw_[j + 1];
    now_raw_[h_] = raw_at_horizon_m3_s;
  }

  // The window of led, shaped references (plus two samples for derivatives).
  void window(ReferenceWindow<T>& w) const {
    w.steps = m_;
    w.shaped_now_m3_s = shaped_now_;
    T s = shaped_;
    T led[kWindow + kMaxLeadSteps + 2]{};
    const std::size_t n = m_ + lead_ + 2;
    for (std::size_t i = 0; i <= n; ++i) {
      led[i] = s;
      const T raw = i < m_ ? raw_[i] : raw_[m_];
      s = a_ * s + (T(1) - a_) * raw;
    }
    for (std::size_t j = 0; j <= m_; ++j) {
      w.flow_m3_s[j] = led[j + lead_];
      w.omega_rad_s[j] = map_.speed_rad_s(w.flow_m3_s[j]);
    }
    const T w0 = map_.speed_rad_s(led[lead_]);
    const T w1 = map_.speed_rad_s(led[lead_ + 1]);
    const T w2 = map_.speed_rad_s(led[lead_ + 2]);
    const T inv_ts = T(1) / ts_;
    w.omega_dot_rad_s2 = (w1 - w0) * inv_ts;
    w.omega_ddot_rad_s3 = (w2 - T(2) * w1 + w0) * inv_ts * inv_ts;
  }

  T shaped_now_m3_s() const { return shaped_now_; }
  std::size_t preview_steps() const { return m_; }

 private:
  T raw_[kWindow]{};
  T now_raw_[kWindow]{};  // raw demand for k .. k + h
  T shaped_{};
  T shaped_now_{};
  T a_{};
  T ts_{};
  std::size_t m_ = 0;
  std::size_t h_ = 0;
  std::size_t lead_ = 0;
  FlowToSpeed<T> map_{};
};

}  // namespace fuelpump::core
