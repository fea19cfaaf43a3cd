// A kernel that allocates. It must NOT link (test pil.no_heap): the target has no heap,
// and firmware/targets/cortex_m4/CMakeLists.txt turns malloc into an undefined symbol.
#include <cstdlib>

#include "fuelpump/pil/kernel.hpp"

namespace {

struct HeapCanaryKernel final : fuelpump::pil::PilKernel {
  std::size_t input_bytes() const override { return 4; }
  std::size_t output_bytes() const override { return 4; }
  void reset() override {}
  void step(const void*, void* out) override { *static_cast<void**>(out) = std::malloc(16); }
};

HeapCanaryKernel g_kernel;

}  // namespace

fuelpump::pil::PilKernel& fuelpump::pil::pil_kernel() { return g_kernel; }
