#pragma once
// A scenario's plant parameter errors applied to a plant's parameters: one
// definition for the in-process simulation and the emulator process.
#include "fuelpump/plant/params.hpp"
#include "fuelpump/rig/scenario.hpp"

namespace fuelpump::rig {

inline plant::PlantParams apply_plant_errors(plant::PlantParams p, const PlantErrors& e) {
  p.motor.R_ohm = e.R_ohm(p.motor.R_ohm);
  p.motor.L_H = e.L_H(p.motor.L_H);
  p.motor.J_kg_m2 = e.J_kg_m2(p.motor.J_kg_m2);
  p.motor.B_Nm_s = e.B_N_m_s(p.motor.B_Nm_s);
  p.motor.psi_Wb = e.psi_Wb(p.motor.psi_Wb);
  return p;
}

}  // namespace fuelpump::rig
