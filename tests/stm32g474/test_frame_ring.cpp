// Received-frame ring between the FDCAN interrupt and the main loop (stm32g4_frame_ring.hpp).
#include <gtest/gtest.h>

#include "stm32g4_frame_ring.hpp"

namespace g4 = fuelpump::targets::stm32g4;

namespace {
fuelpump::hal::CanFrame frame(std::uint32_t id) {
  fuelpump::hal::CanFrame f{};
  f.id = id;
  f.len = 1;
  f.data[0] = static_cast<std::uint8_t>(id & 0xFFu);
  return f;
}
}  // namespace

TEST(Stm32g4FrameRing, FifoOrderDropsWhenFull) {
  g4::FrameRing<4> ring;
  fuelpump::hal::CanFrame out{};
  EXPECT_FALSE(ring.pop(out));
  for (std::uint32_t i = 0; i < 4u; ++i) EXPECT_TRUE(ring.push(frame(0x200u + i)));
  EXPECT_FALSE(ring.push(frame(0x2FFu)));
  EXPECT_EQ(ring.dropped(), 1u);
  EXPECT_EQ(ring.size(), 4u);
  for (std::uint32_t i = 0; i < 4u; ++i) {
    ASSERT_TRUE(ring.pop(out));
    EXPECT_EQ(out.id, 0x200u + i);
    EXPECT_EQ(out.data[0], static_cast<std::uint8_t>(i));
  }
  EXPECT_FALSE(ring.pop(out));
}

TEST(Stm32g4FrameRing, WrapsAround) {
  g4::FrameRing<2> ring;
  fuelpump::hal::CanFrame out{};
  for (std::uint32_t i = 0; i < 1000u; ++i) {
    ASSERT_TRUE(ring.push(frame(i & 0x7FFu)));
    ASSERT_TRUE(ring.pop(out));
    EXPECT_EQ(out.id, i & 0x7FFu);
  }
  EXPECT_EQ(ring.dropped(), 0u);
}
