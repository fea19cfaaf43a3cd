#include "fuelpump/protocol/e2e.hpp"

namespace fuelpump::protocol {

RxStatus E2eChannel::check(const CanFrame& f, std::uint64_t now_us) {
  const RxStatus st = evaluate(f, now_us);
  if (st == RxStatus::kOk) {
    has_accepted_ = true;
    last_accept_us_ = now_us;
    last_counter_ = ref_;
    ++accepted_;
  } else {
    rejects_.count(st);
  }
  return st;
}

RxStatus E2eChannel::evaluate(const CanFrame& f, std::uint64_t now_us) {
  const MessageDef& m = *def_;
  RxStatus st = check_shape(m, f);
  if (st != RxStatus::kOk) return st;
  if (e2e_crc(m.e2e_data_id, f.data) != f.data[0]) return RxStatus::kBadCrc;
  const std::uint8_t counter = e2e_counter(f.data);
  if (counter == kAliveCounterInvalid) return RxStatus::kBadCounter;

  // Sequence. The reference counts only while the message is fresh: before the first
  // accepted frame, after reset() and after a timeout the stream starts over.
  if (has_ref_ && stale(now_us)) has_ref_ = false;
  if (has_ref_) {
    const auto delta = static_cast<std::uint8_t>((counter + kAliveCounterModulus - ref_) % kAliveCounterModulus);
    if (delta == 0U) return RxStatus::kRepeated;
    ref_ = counter;
    if (delta > m.e2e_max_delta) {
      ++resyncs_;
      return RxStatus::kLost;
    }
    lost_frames_ += delta - 1U;
  } else {
    has_ref_ = true;
    ref_ = counter;
  }

  st = check_content(m, f);
  return st;
}

bool E2eChannel::stale(std::uint64_t now_us) const {
  if (!has_accepted_) return true;
  // A stamp from the future means two time bases were mixed: never fresh.
  if (now_us < last_accept_us_) return true;
  return now_us - last_accept_us_ >= timeout_us();
}

void E2eChannel::reset() {
  has_ref_ = false;
  ref_ = 0;
  has_accepted_ = false;
  last_counter_ = kAliveCounterInvalid;
  last_accept_us_ = 0;
}

CommandRx CommandReceiver::process(const CanFrame& f, std::uint64_t now_us) {
  CommandRx r;
  if (f.id == kIdFuelCommand) {
    r.kind = CommandKind::kFuel;
    const RxResult<FuelCommand> x = fuel_.process(f, now_us);
    r.status = x.status;
    if (x.ok()) r.fuel = x.value;
  } else if (f.id == kIdDriveControl) {
    r.kind = CommandKind::kControl;
    const RxResult<DriveControl> x = control_.process(f, now_us);
    r.status = x.status;
    if (x.ok()) r.control = x.value;
  } else {
    r.kind = CommandKind::kNone;
    r.status = RxStatus::kUnknownId;
    ++unknown_id_;
  }
  return r;
}

RejectCounters CommandReceiver::rejects() const {
  RejectCounters t = fuel_.rejects();
  t.add(control_.rejects());
  t.by_reason[reject_index(RxStatus::kUnknownId)] += unknown_id_;
  return t;
}

void CommandReceiver::fill_status(TelemetryStatus& s) const {
  const RejectCounters t = rejects();
  for (unsigned i = 0; i < kRejectReasonCount; ++i) s.rejected[i] = static_cast<std::uint8_t>(t.by_reason[i] & 0x1FU);
  s.last_counter = fuel_.channel().last_counter();
}

void CommandReceiver::reset() {
  fuel_.reset();
  control_.reset();
}

}  // namespace fuelpump::protocol
