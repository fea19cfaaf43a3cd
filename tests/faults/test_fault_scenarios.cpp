// [[faults]] in scenario files: every entry read, every bad one refused with
// its place and a clear message (FILE:LINE:COL).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "fuelpump/rig/scenario.hpp"

namespace rig = fuelpump::rig;
using K = fuelpump::plant::FaultEvent::Kind;

namespace {
const char* const kHead =
    "name = \"t\"\nduration_s = 0.5\n[start]\nflow_lpm = 35.0\n[command]\nsegments = []\n";

std::string write(const std::string& faults) {
  static int n = 0;
  const std::string path = ::testing::TempDir() + "/fault_scenario_" + std::to_string(::getpid()) + "_" + std::to_string(n++) + ".toml";
  std::ofstream(path) << kHead << faults;
  return path;
}

std::string error_of(const std::string& faults) {
  try {
    rig::load_scenario(write(faults));
  } catch (const rig::ScenarioError& e) {
    return std::to_string(e.line()) + ": " + e.message();
  }
  return "no error";
}
}  // namespace

TEST(FaultScenario, EveryKindIsRead) {
  const rig::Scenario sc = rig::load_scenario(write(
      "[[faults]]\nkind = \"phase_open\"\nat_s = 0.1\nphase = \"b2\"\n"
      "[[faults]]\nkind = \"current_offset\"\nat_s = 0.1\nuntil_s = 0.2\nphase = \"c1\"\noffset_A = -4.5\n"
      "[[faults]]\nkind = \"current_stuck\"\nat_s = 0.1\nphase = \"a1\"\nvalue_A = 3.0\n"
      "[[faults]]\nkind = \"angle_frozen\"\nat_s = 0.2\n"
      "[[faults]]\nkind = \"angle_noise\"\nat_s = 0.2\nsigma_rad = 0.1\n"
      "[[faults]]\nkind = \"flowmeter_stuck\"\nat_s = 0.3\n"
      "[[faults]]\nkind = \"flowmeter_bias\"\nat_s = 0.3\nbias_lpm = 6.0\n"
      "[[faults]]\nkind = \"bus_profile\"\nat_s = 0.1\nprofile = \"mil704f_normal_under\"\n"
      "[[faults]]\nkind = \"bus_profile\"\nat_s = 0.3\npoints = [[0.0, 270.0], [0.01, 150.0], [0.02, 270.0]]\n"));
  ASSERT_EQ(sc.faults.size(), 9U);
  EXPECT_EQ(sc.faults[0].kind, K::kPhaseOpen);
  EXPECT_EQ(sc.faults[0].phase, 4);
  EXPECT_EQ(sc.faults[1].phase, 2);
  EXPECT_DOUBLE_EQ(sc.faults[1].value, -4.5);
  EXPECT_DOUBLE_EQ(sc.faults[1].until_s, 0.2);
  EXPECT_TRUE(sc.faults[2].has_value);
  EXPECT_DOUBLE_EQ(sc.faults[4].value, 0.1);
  EXPECT_DOUBLE_EQ(sc.faults[6].value, rig::lpm_to_m3_s(6.0));
  EXPECT_EQ(sc.faults[7].points.size(), fuelpump::plant::bus_profile_named("mil704f_normal_under").size());
  EXPECT_DOUBLE_EQ(sc.faults[7].points[1].vdc_V, 200.0);
  ASSERT_EQ(sc.faults[8].points.size(), 3U);
  EXPECT_DOUBLE_EQ(sc.faults[8].points[1].vdc_V, 150.0);
}

TEST(FaultScenario, BadEntriesAreRefusedAtTheirPlace) {
  EXPECT_EQ(error_of("[[faults]]\nkind = \"phase_gone\"\nat_s = 0.1\n"),
            "8: unknown fault kind 'phase_gone' in fault 1 of [[faults]] (known: phase_open, current_stuck, "
            "current_offset, angle_frozen, angle_noise, flowmeter_stuck, flowmeter_bias, bus_profile)");
  EXPECT_EQ(error_of("[[faults]]\nkind = \"phase_open\"\nat_s = 0.1\nphase = \"d1\"\n"),
            "10: 'phase' in fault 1 of [[faults]] (phase_open) must be a1, b1, c1, a2, b2 or c2, got 'd1'");
  EXPECT_EQ(error_of("[[faults]]\nkind = \"phase_open\"\nat_s = 0.9\nphase = \"a1\"\n"),
            "9: 'at_s' in fault 1 of [[faults]] (phase_open) must be in [0, 0.5] s (inside the run), got 0.9");
  EXPECT_EQ(error_of("[[faults]]\nkind = \"phase_open\"\nat_s = 0.1\nphase = \"a1\"\nuntil_s = 0.2\n"),
            "11: unknown key 'until_s' in fault 1 of [[faults]] (phase_open) (allowed: kind, at_s, phase)");
  EXPECT_EQ(error_of("[[faults]]\nkind = \"phase_open\"\nat_s = 0.1\nphase = \"a1\"\n"
                     "[[faults]]\nkind = \"phase_open\"\nat_s = 0.2\nphase = \"b1\"\n"),
            "11: fault 2 of [[faults]] (phase_open): one open phase per run is modelled (there is one already)");
  EXPECT_EQ(error_of("[[faults]]\nkind = \"current_offset\"\nat_s = 0.1\nphase = \"a1\"\n"),
            "7: missing required key 'offset_A' in fault 1 of [[faults]] (current_offset)");
  EXPECT_EQ(error_of("[[faults]]\nkind = \"current_offset\"\nat_s = 0.2\nuntil_s = 0.1\nphase = \"a1\"\noffset_A = 1\n"),
            "10: until_s = 0.1 in fault 1 of [[faults]] (current_offset) must be after at_s = 0.2");
  EXPECT_EQ(error_of("[[faults]]\nkind = \"angle_noise\"\nat_s = 0.1\nsigma_rad = -1\n"),
            "10: 'sigma_rad' in fault 1 of [[faults]] (angle_noise) must be positive, got -1");
  EXPECT_EQ(error_of("[[faults]]\nkind = \"bus_profile\"\nat_s = 0.1\nprofile = \"mil704f_brownout\"\n"),
            "10: unknown bus profile 'mil704f_brownout' in fault 1 of [[faults]] (bus_profile) (known: "
            "mil704f_normal_over, mil704f_normal_under, mil704f_abnormal_over, mil704f_abnormal_under)");
  EXPECT_EQ(error_of("[[faults]]\nkind = \"bus_profile\"\nat_s = 0.1\npoints = [[0.0, 270.0], [0.0, 200.0]]\n"),
            "10: t_s in 'points' of fault 1 of [[faults]] (bus_profile) must increase: 0 is not after 0");
  EXPECT_EQ(error_of("[[faults]]\nkind = \"bus_profile\"\nat_s = 0.1\npoints = [[0.0, -5.0]]\n"),
            "10: vdc_V in 'points' of fault 1 of [[faults]] (bus_profile) must be in (0, 1000] V, got -5");
  EXPECT_EQ(error_of("[[faults]]\nkind = \"bus_profile\"\nat_s = 0.1\n"),
            "7: fault 1 of [[faults]] (bus_profile) takes either 'profile' (a MIL-STD-704F envelope by name) or "
            "'points' ([[t_s, vdc_V], ...])");
  EXPECT_EQ(error_of("[faults]\nkind = 1\n"), "7: 'faults' must be an array of tables ([[faults]]), got a table");
}
