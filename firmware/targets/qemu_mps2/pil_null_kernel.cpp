#include <cstddef>

#include "pil_measure.hpp"

namespace fuelpump::targets::qemu_mps2 {
namespace {

struct NullKernel final : pil::PilKernel {
  std::size_t input_bytes() const override { return 0; }
  std::size_t output_bytes() const override { return 0; }
  void reset() override {}
  void step(const void*, void*) override {}
};

NullKernel g_null_kernel;

}  // namespace

pil::PilKernel& null_kernel() { return g_null_kernel; }

}  // namespace fuelpump::targets::qemu_mps2
