// The SocketCAN record codec (byte layouts computed by hand from <linux/can.h>) and the kernel's
// receive rules, with the cases checked on a real 6.1 kernel (shared/reference/io.md §1a, §1d).
#include <linux/can.h>
#include <linux/can/error.h>

#include <gtest/gtest.h>

#include "seamtrack/io/can_codec.hpp"

namespace seamtrack::io {
namespace {

CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended = false) {
  return CanFrame::data_frame(id, bytes, extended);
}

TEST(CanFdLengths, DlcTableIsTheStandardOne) {
  const std::uint8_t expected[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (std::uint8_t dlc = 0; dlc < 16; ++dlc) {
    EXPECT_EQ(can_fd_dlc_to_length(dlc), expected[dlc]);
    EXPECT_EQ(can_fd_length_to_dlc(expected[dlc]), dlc);
  }
  EXPECT_FALSE(can_fd_dlc_to_length(16));
  for (std::size_t len : {9, 10, 11, 13, 33, 63, 65}) {
    EXPECT_FALSE(can_fd_length_to_dlc(len)) << len;
    EXPECT_FALSE(is_valid_can_fd_length(len)) << len;
  }
}

TEST(CanValidate, NamesTheBrokenRule) {
  EXPECT_TRUE(validate(frame(0x7FF, {})).ok());
  EXPECT_TRUE(validate(frame(0x1FFFFFFF, {}, true)).ok());
  auto s = validate(frame(0x800, {}));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("does not fit in 11 bits"), std::string::npos)
      << s.error().message;
  s = validate(frame(0x20000000, {}, true));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("29 bits"), std::string::npos);

  CanFrame f = frame(0x123, {});
  f.len = 9;
  s = validate(f);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("len 9 exceeds 8"), std::string::npos) << s.error().message;
  f.fd = true;
  s = validate(f);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("not a CAN FD length"), std::string::npos) << s.error().message;
  f.len = 12;
  EXPECT_TRUE(validate(f).ok());
  f.remote = true;
  s = validate(f);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("RTR"), std::string::npos);

  CanFrame classic = frame(0x1, {});
  classic.bitrate_switch = true;
  EXPECT_FALSE(validate(classic).ok());
  CanFrame err = CanFrame::error_frame(CAN_ERR_BUSOFF);
  EXPECT_TRUE(validate(err).ok());
  err.fd = true;
  EXPECT_FALSE(validate(err).ok());
}

TEST(CanCodec, ClassicRecordLayoutIsStructCanFrame) {
  auto r = encode_can_record(frame(0x123, {0x11, 0x22, 0x33}));
  ASSERT_TRUE(r.ok()) << r.error().message;
  // can_id 0x00000123 little-endian (host order on x86-64), len 3, pad, res0, len8_dlc, data[8].
  const CanRecord expected{0x23, 0x01, 0, 0, 3, 0, 0, 0, 0x11, 0x22, 0x33, 0, 0, 0, 0, 0};
  EXPECT_EQ(*r, expected);

  auto ext = encode_can_record(frame(0x18FF1234, {0xDE, 0xAD}, true));
  ASSERT_TRUE(ext.ok());
  EXPECT_EQ((*ext)[0], 0x34);
  EXPECT_EQ((*ext)[1], 0x12);
  EXPECT_EQ((*ext)[2], 0xFF);
  EXPECT_EQ((*ext)[3], 0x98);  // 0x18 | CAN_EFF_FLAG >> 24
  EXPECT_EQ((*ext)[4], 2);

  CanFrame rtr = frame(0x321, {});
  rtr.remote = true;
  rtr.len = 2;
  auto remote = encode_can_record(rtr);
  ASSERT_TRUE(remote.ok());
  EXPECT_EQ((*remote)[3], 0x40);  // CAN_RTR_FLAG
  EXPECT_EQ((*remote)[4], 2);
  EXPECT_EQ((*remote)[8], 0);

  auto err = encode_can_record(CanFrame::error_frame(CAN_ERR_BUSOFF));
  ASSERT_TRUE(err.ok());
  EXPECT_EQ((*err)[0], 0x40);
  EXPECT_EQ((*err)[3], 0x20);  // CAN_ERR_FLAG
  EXPECT_EQ((*err)[4], 8);
}

TEST(CanCodec, FdRecordLayoutIsStructCanfdFrame) {
  CanFrame f = frame(0x7AB, {});
  f.fd = true;
  f.bitrate_switch = true;
  f.len = 12;
  for (int i = 0; i < 12; ++i) f.data[i] = static_cast<std::uint8_t>(i);
  auto r = encode_can_fd_record(f);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ((*r)[0], 0xAB);
  EXPECT_EQ((*r)[1], 0x07);
  EXPECT_EQ((*r)[4], 12);
  EXPECT_EQ((*r)[5], CANFD_FDF | CANFD_BRS);
  EXPECT_EQ((*r)[8 + 11], 11);
  EXPECT_EQ((*r)[8 + 12], 0);
  EXPECT_FALSE(encode_can_record(f).ok());
  EXPECT_FALSE(encode_can_fd_record(frame(0x1, {})).ok());
}

TEST(CanCodec, RoundTripsEveryKind) {
  std::vector<CanFrame> frames{frame(0x000, {}), frame(0x7FF, {1, 2, 3, 4, 5, 6, 7, 8}),
                               frame(0x1FFFFFFF, {0xAA}, true), CanFrame::error_frame(CAN_ERR_ACK)};
  CanFrame rtr = frame(0x12345, {}, true);
  rtr.remote = true;
  rtr.len = 8;
  frames.push_back(rtr);
  for (std::uint8_t len : {0, 8, 12, 16, 20, 24, 32, 48, 64}) {
    CanFrame fd = frame(0x100 + len, {}, len % 2 == 0 && len > 16);
    fd.fd = true;
    fd.len = len;
    fd.error_state_indicator = len == 64;
    for (int i = 0; i < len; ++i) fd.data[i] = static_cast<std::uint8_t>(0xF0 ^ i);
    frames.push_back(fd);
  }
  for (const CanFrame& f : frames) {
    auto bytes = encode_socketcan(f);
    ASSERT_TRUE(bytes.ok()) << bytes.error().message;
    EXPECT_EQ(bytes->size(), f.fd ? kCanFdRecordSize : kCanRecordSize);
    auto back = decode_socketcan(*bytes);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(*back, f) << "id 0x" << std::hex << f.id;
  }
}

TEST(CanCodec, RefusesShortOddAndInconsistentRecords) {
  std::vector<std::uint8_t> bytes(15, 0);
  auto r = decode_socketcan(bytes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("not 15"), std::string::npos) << r.error().message;
  EXPECT_FALSE(decode_socketcan({}).ok());
  EXPECT_FALSE(decode_socketcan(std::vector<std::uint8_t>(71, 0)).ok());

  CanRecord classic = *encode_can_record(frame(0x123, {1}));
  classic[4] = 9;  // len 9 on classic CAN
  EXPECT_FALSE(decode_socketcan(classic).ok());
  classic[4] = 1;
  classic[1] = 0x08;  // 0x823 without CAN_EFF_FLAG
  r = decode_socketcan(classic);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("bits above 11"), std::string::npos) << r.error().message;

  CanFdRecord fd{};
  fd[4] = 13;
  EXPECT_FALSE(decode_socketcan(fd).ok());
  fd[4] = 8;
  fd[3] = 0x40;  // RTR on FD
  EXPECT_FALSE(decode_socketcan(fd).ok());
}

// --- the kernel's receive rules ------------------------------------------------------------------

TEST(CanFilterRules, MaskWithoutEffFlagAlsoPassesExtendedIds) {
  const CanFilter f{0x100, 0x700};  // verified on 6.1: passes 0x123, blocks 0x223, passes ext 0x1FF
  EXPECT_TRUE(matches(f, frame(0x123, {})));
  EXPECT_FALSE(matches(f, frame(0x223, {})));
  EXPECT_TRUE(matches(f, frame(0x1FF, {}, true)));
  CanFrame rtr = frame(0x100, {});
  rtr.remote = true;
  EXPECT_TRUE(matches(f, rtr));  // nor does it look at RTR
}

TEST(CanFilterRules, ExactFiltersLookAtFormatAndRtr) {
  const CanFilter sff = CanFilter::standard(0x123);
  EXPECT_TRUE(matches(sff, frame(0x123, {})));
  EXPECT_FALSE(matches(sff, frame(0x123, {}, true)));
  CanFrame rtr = frame(0x123, {});
  rtr.remote = true;
  EXPECT_FALSE(matches(sff, rtr));
  const CanFilter eff = CanFilter::extended(0x18FF1234);
  EXPECT_TRUE(matches(eff, frame(0x18FF1234, {}, true)));
  EXPECT_FALSE(matches(eff, frame(0x18FF1235, {}, true)));
  EXPECT_FALSE(matches(eff, frame(0x234, {})));
}

TEST(CanFilterRules, SffOnlyFilterIgnoresUpperIdentifierBits) {
  // EFF in the mask but not in the id: the kernel narrows the mask to 11 bits + EFF + RTR.
  const CanFilter f{0x123, CAN_EFF_FLAG | CAN_EFF_MASK};
  EXPECT_TRUE(matches(f, frame(0x123, {})));
  EXPECT_FALSE(matches(f, frame(0x123, {}, true)));
}

TEST(CanFilterRules, InvertedFilterPassesEverythingElse) {
  const CanFilter f = CanFilter::inverted({0x100, 0x700});
  EXPECT_EQ(f.id, 0x100u | CAN_INV_FILTER);
  EXPECT_FALSE(matches(f, frame(0x123, {})));
  EXPECT_TRUE(matches(f, frame(0x223, {})));
  EXPECT_FALSE(matches(f, frame(0x1FF, {}, true)));
  EXPECT_FALSE(matches(f, CanFrame::error_frame(CAN_ERR_BUSOFF)));  // never error frames
}

TEST(CanFilterRules, DefaultsPassAllDataFramesAndNoErrorFrames) {
  const CanReceiveRules rules;
  EXPECT_TRUE(passes(rules, frame(0x7FF, {})));
  EXPECT_TRUE(passes(rules, frame(0x1FFFFFFF, {}, true)));
  EXPECT_FALSE(
      passes(rules, CanFrame::error_frame(CAN_ERR_BUSOFF)));  // the default error mask is 0
  CanFrame fd = frame(0x1, {});
  fd.fd = true;
  EXPECT_FALSE(passes(rules, fd));  // 72-byte frames only with CAN_RAW_FD_FRAMES
  EXPECT_TRUE(passes(CanReceiveRules{.fd_frames = true}, fd));
  EXPECT_FALSE(passes(CanReceiveRules{.filters = {}}, frame(0x1, {})));  // zero filters: nothing
}

TEST(CanFilterRules, ErrorMaskSelectsErrorClasses) {
  const std::vector<CanFilter> filters{CanFilter::standard(0x123)};
  // Verified on 6.1: BUSOFF delivered with the mask BUSOFF, ACK dropped.
  EXPECT_TRUE(passes(filters, CAN_ERR_BUSOFF, CanFrame::error_frame(CAN_ERR_BUSOFF)));
  EXPECT_FALSE(passes(filters, CAN_ERR_BUSOFF, CanFrame::error_frame(CAN_ERR_ACK)));
  EXPECT_TRUE(passes(filters, CAN_ERR_MASK, CanFrame::error_frame(CAN_ERR_ACK | CAN_ERR_PROT)));
  EXPECT_TRUE(passes(filters, CAN_ERR_BUSOFF, frame(0x123, {})));
  EXPECT_FALSE(passes(filters, CAN_ERR_MASK, frame(0x124, {})));
  // A data filter never lets an error frame through, even one with a matching "id".
  EXPECT_FALSE(passes(std::vector<CanFilter>{{0, 0}}, 0, CanFrame::error_frame(CAN_ERR_BUSOFF)));
  // A filter whose mask has CAN_ERR_FLAG is an error-class filter.
  const CanFilter err_filter{0, CAN_ERR_FLAG | CAN_ERR_ACK};
  EXPECT_TRUE(matches(err_filter, CanFrame::error_frame(CAN_ERR_ACK)));
  EXPECT_FALSE(matches(err_filter, CanFrame::error_frame(CAN_ERR_BUSOFF)));
  EXPECT_FALSE(matches(err_filter, frame(0x20, {})));
}

}  // namespace
}  // namespace seamtrack::io
