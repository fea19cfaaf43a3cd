// The E2E receivers: every rejection path, sequence and resynchronisation, timeout.
#include <gtest/gtest.h>

#include <cstdint>

#include "fuelpump/protocol/protocol.hpp"

namespace fp = fuelpump::protocol;
using fuelpump::hal::CanFrame;
using fp::RxStatus;

namespace {

constexpr std::uint64_t kMs = 1000;  // receiver time is in microseconds

CanFrame fuel(float flow, std::uint8_t counter) {
  CanFrame f;
  fp::encode(fp::FuelCommand{flow, 10.0F}, counter, f);
  return f;
}

CanFrame control(bool enable, fp::Controller k, std::uint8_t counter) {
  fp::DriveControl c{};
  c.enable = enable;
  c.controller = k;
  CanFrame f;
  fp::encode(c, counter, f);
  return f;
}

void reprotect(CanFrame& f, std::uint16_t data_id) { f.data[0] = fp::e2e_crc(data_id, f.data); }

}  // namespace

TEST(E2eReceiver, AcceptsAFullCounterCycleRepeatedly) {
  fp::E2eReceiver<fp::FuelCommand> rx;
  std::uint64_t t = 0;
  fp::AliveCounter c;
  for (int i = 0; i < 60; ++i) {
    const std::uint8_t n = c.take();
    const fp::RxResult<fp::FuelCommand> r = rx.process(fuel(static_cast<float>(i), n), t);
    ASSERT_EQ(r.status, RxStatus::kOk) << i;
    ASSERT_NE(r.get(), nullptr);
    EXPECT_EQ(r.value.flow_lpm, static_cast<float>(i));
    EXPECT_EQ(rx.channel().last_counter(), n);
    t += 500;
  }
  EXPECT_EQ(rx.channel().accepted(), 60U);
  EXPECT_EQ(rx.rejects().total(), 0U);
  EXPECT_EQ(rx.channel().lost_frames(), 0U);
}

TEST(E2eReceiver, BadLength) {
  fp::CommandReceiver rx;
  CanFrame f = fuel(20.0F, 0);
  for (unsigned len : {0U, 1U, 7U}) {
    CanFrame g = f;
    g.len = static_cast<std::uint8_t>(len);
    const fp::CommandRx r = rx.process(g, 0);
    EXPECT_EQ(r.status, RxStatus::kBadLength);
    EXPECT_EQ(r.kind, fp::CommandKind::kFuel);
    EXPECT_EQ(r.fuel.flow_lpm, 0.0F) << "never applied";
  }
  CanFrame g = f;
  g.fd = true;  // an 8-byte CAN FD frame is not the classic message
  EXPECT_EQ(rx.process(g, 0).status, RxStatus::kBadLength);
  g.len = 12;
  EXPECT_EQ(rx.process(g, 0).status, RxStatus::kBadLength);
  EXPECT_EQ(rx.rejects().of(RxStatus::kBadLength), 5U);
  EXPECT_EQ(rx.process(f, 0).status, RxStatus::kOk) << "the rejections did not disturb the sequence";
}

TEST(E2eReceiver, UnknownId) {
  fp::CommandReceiver rx;
  CanFrame f = fuel(20.0F, 0);
  for (std::uint32_t id : {0x202U, 0x100U, 0x300U, 0x7FFU, 0x200U | fuelpump::hal::kCanEffFlag}) {
    CanFrame g = f;
    g.id = id;
    const fp::CommandRx r = rx.process(g, 0);
    EXPECT_EQ(r.status, RxStatus::kUnknownId) << std::hex << id;
    EXPECT_EQ(r.kind, fp::CommandKind::kNone);
  }
  EXPECT_EQ(rx.rejects().of(RxStatus::kUnknownId), 5U);
  // A single-message receiver refuses the other message's id.
  fp::E2eReceiver<fp::FuelCommand> only_fuel;
  EXPECT_EQ(only_fuel.process(control(true, fp::Controller::kPi, 0), 0).status, RxStatus::kUnknownId);
  EXPECT_EQ(only_fuel.rejects().of(RxStatus::kUnknownId), 1U);
}

// Every byte flipped (and every single bit) breaks the CRC.
TEST(E2eReceiver, BadCrcOnEveryByteAndBit) {
  fp::CommandReceiver rx;
  std::uint32_t expected = 0;
  for (const CanFrame& good : {fuel(56.789F, 4), control(true, fp::Controller::kSmc, 4)}) {
    for (unsigned byte = 0; byte < 8; ++byte) {
      CanFrame g = good;
      g.data[byte] = static_cast<std::uint8_t>(g.data[byte] ^ 0xFFU);
      const fp::CommandRx r = rx.process(g, 0);
      EXPECT_EQ(r.status, RxStatus::kBadCrc) << "byte " << byte;
      EXPECT_FALSE(r.ok());
      ++expected;
      for (unsigned bit = 0; bit < 8; ++bit) {
        CanFrame h = good;
        h.data[byte] = static_cast<std::uint8_t>(h.data[byte] ^ (1U << bit));
        EXPECT_EQ(rx.process(h, 0).status, RxStatus::kBadCrc) << "byte " << byte << " bit " << bit;
        ++expected;
      }
    }
  }
  EXPECT_EQ(rx.rejects().of(RxStatus::kBadCrc), expected);
  EXPECT_EQ(rx.rejects().total(), expected);
  EXPECT_FALSE(rx.fuel().channel().ever_accepted());
}

// The Data ID: a DriveControl payload under the FuelCommand id fails the CRC.
TEST(E2eReceiver, DataIdSeparatesMessages) {
  fp::CommandReceiver rx;
  CanFrame g = control(false, fp::Controller::kPi, 0);
  g.id = fp::kIdFuelCommand;
  EXPECT_EQ(rx.process(g, 0).status, RxStatus::kBadCrc);
}

TEST(E2eReceiver, BadCounterFifteen) {
  fp::CommandReceiver rx;
  const fp::CommandRx r = rx.process(fuel(30.0F, 15), 0);
  EXPECT_EQ(r.status, RxStatus::kBadCounter);
  EXPECT_EQ(rx.rejects().of(RxStatus::kBadCounter), 1U);
  EXPECT_EQ(rx.process(fuel(30.0F, 0), 0).status, RxStatus::kOk);
}

TEST(E2eReceiver, RepeatedCounterRejectedReferenceKept) {
  fp::CommandReceiver rx;
  ASSERT_EQ(rx.process(fuel(10.0F, 5), 0).status, RxStatus::kOk);
  const fp::CommandRx r = rx.process(fuel(11.0F, 5), 500);
  EXPECT_EQ(r.status, RxStatus::kRepeated);
  EXPECT_EQ(r.fuel.flow_lpm, 0.0F) << "not applied";
  EXPECT_EQ(rx.process(fuel(11.0F, 5), 600).status, RxStatus::kRepeated);
  const fp::CommandRx next = rx.process(fuel(12.0F, 6), 1000);
  EXPECT_EQ(next.status, RxStatus::kOk);
  EXPECT_EQ(next.fuel.flow_lpm, 12.0F);
  EXPECT_EQ(rx.rejects().of(RxStatus::kRepeated), 2U);
}

TEST(E2eReceiver, CounterDeltaUpToTwoAcceptedAndCountedAsLost) {
  fp::E2eReceiver<fp::FuelCommand> rx;
  ASSERT_EQ(rx.process(fuel(1.0F, 13), 0).status, RxStatus::kOk);
  EXPECT_EQ(rx.process(fuel(1.0F, 0), 500).status, RxStatus::kOk);  // 13 -> 0: delta 2 across the wrap
  EXPECT_EQ(rx.channel().lost_frames(), 1U);
  EXPECT_EQ(rx.process(fuel(1.0F, 1), 1000).status, RxStatus::kOk);  // delta 1
  EXPECT_EQ(rx.channel().lost_frames(), 1U);
}

// Jump > 2: rejected as kLost; the frame becomes the reference, the next one passes.
TEST(E2eReceiver, CounterJumpRejectedAsLostThenResynchronises) {
  for (std::uint8_t jump = 3; jump <= 14; ++jump) {
    fp::CommandReceiver rx;
    ASSERT_EQ(rx.process(fuel(1.0F, 2), 0).status, RxStatus::kOk);
    const auto c1 = static_cast<std::uint8_t>((2U + jump) % 15U);
    const fp::CommandRx r = rx.process(fuel(2.0F, c1), 500);
    EXPECT_EQ(r.status, RxStatus::kLost) << int{jump};
    EXPECT_EQ(r.fuel.flow_lpm, 0.0F) << "not applied";
    EXPECT_EQ(rx.fuel().channel().resyncs(), 1U);
    const fp::CommandRx again = rx.process(fuel(3.0F, fp::next_alive_counter(c1)), 1000);
    EXPECT_EQ(again.status, RxStatus::kOk) << int{jump};
    EXPECT_EQ(again.fuel.flow_lpm, 3.0F);
    EXPECT_EQ(rx.rejects().of(RxStatus::kLost), 1U);
  }
}

TEST(E2eReceiver, OutOfRangeValues) {
  fp::CommandReceiver rx;
  std::uint8_t n = 0;
  // FlowDemand raw 100001 (100.001 L/min), the largest raw 2^24-1, Horizon raw 1001.
  for (std::uint64_t raw : {100001ULL, 0xFFFFFFULL}) {
    CanFrame f = fuel(1.0F, n);
    fp::set_raw(fp::kFuelCommandSignals[fp::sig::kFuelFlowDemand], raw, f);
    reprotect(f, fp::kFuelCommandDef.e2e_data_id);
    const fp::CommandRx r = rx.process(f, 0);
    EXPECT_EQ(r.status, RxStatus::kOutOfRange) << raw;
    EXPECT_EQ(r.fuel.flow_lpm, 0.0F);
    n = fp::next_alive_counter(n);
  }
  CanFrame h = fuel(1.0F, n);
  fp::set_raw(fp::kFuelCommandSignals[fp::sig::kFuelHorizon], 1001, h);
  reprotect(h, fp::kFuelCommandDef.e2e_data_id);
  EXPECT_EQ(rx.process(h, 0).status, RxStatus::kOutOfRange);
  // Controller 3 does not exist.
  CanFrame c = control(true, fp::Controller::kPi, 0);
  fp::set_raw(fp::kDriveControlSignals[fp::sig::kCtlController], 3, c);
  reprotect(c, fp::kDriveControlDef.e2e_data_id);
  const fp::CommandRx rc = rx.process(c, 0);
  EXPECT_EQ(rc.status, RxStatus::kOutOfRange);
  EXPECT_EQ(rc.kind, fp::CommandKind::kControl);
  EXPECT_FALSE(rc.control.enable) << "not applied";
  EXPECT_EQ(rx.rejects().of(RxStatus::kOutOfRange), 4U);
  EXPECT_FALSE(rx.fuel().channel().ever_accepted());
  EXPECT_TRUE(rx.fuel_stale(0));
}

// A content rejection still moves the sequence reference.
TEST(E2eReceiver, ContentRejectionMovesTheReference) {
  fp::CommandReceiver rx;
  ASSERT_EQ(rx.process(fuel(5.0F, 0), 0).status, RxStatus::kOk);
  CanFrame bad = fuel(5.0F, 1);
  fp::set_raw(fp::kFuelCommandSignals[fp::sig::kFuelFlowDemand], 200000, bad);
  reprotect(bad, fp::kFuelCommandDef.e2e_data_id);
  EXPECT_EQ(rx.process(bad, 500).status, RxStatus::kOutOfRange);
  EXPECT_EQ(rx.process(fuel(5.0F, 1), 600).status, RxStatus::kRepeated);
  EXPECT_EQ(rx.process(fuel(6.0F, 2), 1000).status, RxStatus::kOk);
}

// While stale (here: nothing accepted yet) there is no reference to be out of
// sequence with: the first frame with a valid content is accepted whatever its counter.
TEST(E2eReceiver, NoSequenceRuleBeforeTheFirstAcceptedFrame) {
  fp::CommandReceiver rx;
  CanFrame bad = fuel(5.0F, 4);
  fp::set_raw(fp::kFuelCommandSignals[fp::sig::kFuelFlowDemand], 200000, bad);
  reprotect(bad, fp::kFuelCommandDef.e2e_data_id);
  EXPECT_EQ(rx.process(bad, 0).status, RxStatus::kOutOfRange);
  EXPECT_EQ(rx.process(fuel(5.0F, 4), 100).status, RxStatus::kOk) << "same counter, but nothing accepted before";
  EXPECT_EQ(rx.process(fuel(5.0F, 4), 200).status, RxStatus::kRepeated) << "fresh now: the sequence rule applies";
}

TEST(E2eReceiver, ReservedBitsRejected) {
  fp::CommandReceiver rx;
  CanFrame f = fuel(5.0F, 0);
  f.data[7] = 0x80;
  reprotect(f, fp::kFuelCommandDef.e2e_data_id);
  EXPECT_EQ(rx.process(f, 0).status, RxStatus::kBadReserved);
  CanFrame g = fuel(5.0F, 1);
  g.data[1] = static_cast<std::uint8_t>(g.data[1] | 0x10U);  // high nibble of the counter byte
  reprotect(g, fp::kFuelCommandDef.e2e_data_id);
  EXPECT_EQ(rx.process(g, 0).status, RxStatus::kBadReserved);
  CanFrame c = control(true, fp::Controller::kPi, 0);
  c.data[2] = static_cast<std::uint8_t>(c.data[2] | 0x02U);  // bit 17
  reprotect(c, fp::kDriveControlDef.e2e_data_id);
  EXPECT_EQ(rx.process(c, 0).status, RxStatus::kBadReserved);
  EXPECT_EQ(rx.rejects().of(RxStatus::kBadReserved), 3U);
}

TEST(E2eReceiver, TimeoutAfterFiftyMilliseconds) {
  fp::CommandReceiver rx;
  EXPECT_TRUE(rx.fuel_stale(0)) << "stale before the first frame";
  EXPECT_TRUE(rx.control_stale(0));
  const std::uint64_t t0 = 1000 * kMs;
  ASSERT_EQ(rx.process(fuel(10.0F, 0), t0).status, RxStatus::kOk);
  ASSERT_EQ(rx.process(control(true, fp::Controller::kPasmc, 0), t0).status, RxStatus::kOk);
  EXPECT_FALSE(rx.fuel_stale(t0));
  EXPECT_FALSE(rx.fuel_stale(t0 + 50 * kMs - 1));
  EXPECT_TRUE(rx.fuel_stale(t0 + 50 * kMs));
  EXPECT_FALSE(rx.control_stale(t0 + 50 * kMs - 1));
  EXPECT_TRUE(rx.control_stale(t0 + 50 * kMs));
  // Rejected frames do not refresh the timer.
  EXPECT_EQ(rx.process(fuel(10.0F, 0), t0 + 30 * kMs).status, RxStatus::kRepeated);
  CanFrame broken = fuel(10.0F, 1);
  broken.data[0] ^= 1U;
  EXPECT_EQ(rx.process(broken, t0 + 40 * kMs).status, RxStatus::kBadCrc);
  EXPECT_TRUE(rx.fuel_stale(t0 + 50 * kMs));
  // An accepted frame does.
  ASSERT_EQ(rx.process(fuel(10.0F, 1), t0 + 45 * kMs).status, RxStatus::kOk);
  EXPECT_FALSE(rx.fuel_stale(t0 + 94 * kMs));
  EXPECT_TRUE(rx.fuel_stale(t0 + 95 * kMs));
}

// After a timeout the sequence starts over: any valid counter is accepted.
TEST(E2eReceiver, ResynchronisesAfterTimeout) {
  fp::E2eReceiver<fp::FuelCommand> rx;
  ASSERT_EQ(rx.process(fuel(10.0F, 3), 0).status, RxStatus::kOk);
  // 9 is a jump of 6: within the timeout it is kLost ...
  fp::E2eReceiver<fp::FuelCommand> rx2 = rx;
  EXPECT_EQ(rx2.process(fuel(11.0F, 9), 10 * kMs).status, RxStatus::kLost);
  // ... after it, the first frame is taken as the new reference.
  const fp::RxResult<fp::FuelCommand> r = rx.process(fuel(11.0F, 9), 60 * kMs);
  EXPECT_EQ(r.status, RxStatus::kOk);
  EXPECT_FALSE(rx.stale(60 * kMs));
  EXPECT_EQ(rx.process(fuel(12.0F, 3), 61 * kMs).status, RxStatus::kLost) << "reference is 9 now";
  // Same after reset().
  rx.reset();
  EXPECT_TRUE(rx.stale(61 * kMs));
  EXPECT_EQ(rx.process(fuel(12.0F, 7), 62 * kMs).status, RxStatus::kOk);
}

TEST(E2eReceiver, StatusTelemetryFromCounters) {
  fp::CommandReceiver rx;
  fp::TelemetryStatus s{};
  rx.fill_status(s);
  EXPECT_EQ(s.last_counter, 15) << "none accepted yet";
  ASSERT_EQ(rx.process(fuel(1.0F, 4), 0).status, RxStatus::kOk);
  for (int i = 0; i < 33; ++i) {
    CanFrame g = fuel(1.0F, 5);
    g.data[2] ^= 0xFFU;
    (void)rx.process(g, 0);  // 33 x BadCrc
  }
  CanFrame u = fuel(1.0F, 5);
  u.id = 0x333;
  (void)rx.process(u, 0);
  rx.fill_status(s);
  EXPECT_EQ(s.last_counter, 4);
  EXPECT_EQ(s.rejected[fp::reject_index(RxStatus::kBadCrc)], 33 % 32);
  EXPECT_EQ(s.rejected[fp::reject_index(RxStatus::kUnknownId)], 1);
  EXPECT_EQ(rx.rejects().of(RxStatus::kBadCrc), 33U);
  CanFrame out;
  EXPECT_TRUE(fp::encode(s, out));
}

TEST(E2eReceiver, ValueOnlyOnOk) {
  fp::E2eReceiver<fp::DriveControl> rx;
  CanFrame c = control(true, fp::Controller::kSmc, 0);
  c.data[0] ^= 0x55U;
  const fp::RxResult<fp::DriveControl> bad = rx.process(c, 0);
  EXPECT_EQ(bad.get(), nullptr);
  EXPECT_FALSE(bad.value.enable);
  const fp::RxResult<fp::DriveControl> good = rx.process(control(true, fp::Controller::kSmc, 0), 0);
  ASSERT_NE(good.get(), nullptr);
  EXPECT_TRUE(good.get()->enable);
  EXPECT_EQ(good.get()->controller, fp::Controller::kSmc);
}

TEST(SequenceTracker, HilCounters) {
  fp::SequenceTracker t;
  EXPECT_EQ(t.observe(0xFFFFFFFEU), fp::SeqEvent::kFirst);
  EXPECT_EQ(t.observe(0xFFFFFFFFU), fp::SeqEvent::kNext);
  EXPECT_EQ(t.observe(0U), fp::SeqEvent::kNext);  // wraps
  EXPECT_EQ(t.observe(0U), fp::SeqEvent::kRepeated);
  EXPECT_EQ(t.observe(4U), fp::SeqEvent::kGap);
  EXPECT_EQ(t.missed(), 3U);
  EXPECT_EQ(t.observe(2U), fp::SeqEvent::kBackwards);
  EXPECT_EQ(t.expected(), 5U);
  EXPECT_EQ(t.in_order(), 2U);
}
