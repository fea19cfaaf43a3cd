// A kernel that calls libm. It must NOT link (test pil.no_libm): newlib's sinf differs
// from glibc's, so CMakeLists.txt turns libm calls into undefined symbols in PIL builds.
#include <cmath>

#include "fuelpump/pil/kernel.hpp"

namespace {

struct LibmCanaryKernel final : fuelpump::pil::PilKernel {
  std::size_t input_bytes() const override { return 4; }
  std::size_t output_bytes() const override { return 4; }
  void reset() override {}
  void step(const void* in, void* out) override {
    *static_cast<float*>(out) = std::sin(*static_cast<const float*>(in));
  }
};

LibmCanaryKernel g_kernel;

}  // namespace

fuelpump::pil::PilKernel& fuelpump::pil::pil_kernel() { return g_kernel; }
