#pragma once
// How this target configures and starts the control core (pure, host-tested).
#include "fuelpump/core/drive.hpp"
#include "fuelpump/core/flow_map.hpp"
#include "fuelpump_preview_gains_default.hpp"

namespace fuelpump::targets::stm32g4 {

// DriveConfig defaults (PASMC, 20 kHz current loop, slow loop every 10th period = 2 kHz)
// with the checked-in preview design.
inline fuelpump::core::DriveConfig<float> make_drive_config() {
  fuelpump::core::DriveConfig<float> cfg{};
  cfg.preview = fuelpump::core::generated::kPreviewGainsDefault;
  return cfg;
}

// The flow command whose steady-state speed is zero (Eq. (11)-(12): below about 1 L/min
// the leakage runs backwards, so flow 0 maps to a small negative speed). The drive is
// armed from standstill with reset_steady(standstill_flow(...)): the observer then
// starts at 0 rad/s. Bisection, 60 steps, run once at start-up.
inline float standstill_flow_m3_s(const fuelpump::core::PumpModel<float>& pump) {
  const fuelpump::core::FlowToSpeed<float> map(pump);
  float lo = 0.0f;     // speed(lo) < 0
  float hi = 1.0e-3f;  // 60 L/min: speed(hi) > 0
  if (!(map.speed_rad_s(lo) < 0.0f)) return 0.0f;
  for (int step = 0; step < 60; ++step) {
    const float mid = 0.5f * (lo + hi);
    if (map.speed_rad_s(mid) < 0.0f) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return hi;
}

}  // namespace fuelpump::targets::stm32g4
