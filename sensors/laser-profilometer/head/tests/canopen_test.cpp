// The CiA 301 codec, byte by byte: every expected frame below was written by hand from CiA 301
// (command bytes, little-endian multiplexers and values, COB-IDs), and the SDO pair from the SICK
// DL100 manual's trace (shared/reference/io.md §4).
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "canopen.hpp"
#include "head_objects.hpp"

namespace seamtrack::canopen {
namespace {

CanFrame make(std::uint32_t id, std::vector<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::copy(bytes.begin(), bytes.end(), f.data.begin());
  return f;
}

std::vector<std::uint8_t> bytes_of(const CanFrame& f) {
  return {f.data.begin(), f.data.begin() + f.len};
}

TEST(CanopenCobId, FunctionCodeAndNodeMakeTheElevenBitIdentifier) {
  EXPECT_EQ(cob_id(Function::nmt, 0), 0x000);
  EXPECT_EQ(cob_id(Function::emcy, 0x21), 0x0A1);
  EXPECT_EQ(cob_id(Function::tpdo1, 0x21), 0x1A1);
  EXPECT_EQ(cob_id(Function::rpdo4, 0x7F), 0x57F);
  EXPECT_EQ(cob_id(Function::sdo_tx, 0x21), 0x5A1);
  EXPECT_EQ(cob_id(Function::sdo_rx, 0x21), 0x621);
  EXPECT_EQ(cob_id(Function::heartbeat, 0x21), 0x721);
  const auto split = split_cob_id(make(0x5A1, {}));
  ASSERT_TRUE(split.ok());
  EXPECT_EQ(*split, (CobId{Function::sdo_tx, 0x21}));
}

TEST(CanopenCobId, RefusesFramesOutsideThePredefinedConnectionSet) {
  CanFrame extended = make(0x18FF1234, {});
  extended.extended = true;
  EXPECT_FALSE(split_cob_id(extended).ok());
  CanFrame remote = make(0x721, {});
  remote.remote = true;
  EXPECT_FALSE(split_cob_id(remote).ok());
  CanFrame fd = make(0x1A1, {1, 2});
  fd.fd = true;
  EXPECT_FALSE(split_cob_id(fd).ok());
  CanFrame error = make(0x40, {});
  error.error = true;
  EXPECT_FALSE(split_cob_id(error).ok());
  EXPECT_FALSE(split_cob_id(make(0x800, {})).ok());
}

TEST(CanopenNodeId, OnlyOneTo127AreNodes) {
  EXPECT_FALSE(check_node_id(0, "head").ok());
  EXPECT_TRUE(check_node_id(1, "head").ok());
  EXPECT_TRUE(check_node_id(127, "head").ok());
  const Status s = check_node_id(128, "head");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().message, "head node id 128 (0x80) is outside 1..127 (CiA 301)");
}

TEST(CanopenNmt, StartNodeSixIsZeroOneSix) {  // the SICK DL100 example
  EXPECT_EQ(bytes_of(encode(NmtMessage{NmtCommand::start, 6})),
            (std::vector<std::uint8_t>{0x01, 0x06}));
  EXPECT_EQ(encode(NmtMessage{NmtCommand::start, 6}).id, 0x000U);
  EXPECT_EQ(bytes_of(encode(NmtMessage{NmtCommand::stop, 0x21})),
            (std::vector<std::uint8_t>{0x02, 0x21}));
  EXPECT_EQ(bytes_of(encode(NmtMessage{NmtCommand::enter_pre_operational, 0})),
            (std::vector<std::uint8_t>{0x80, 0x00}));
  EXPECT_EQ(bytes_of(encode(NmtMessage{NmtCommand::reset_node, 0x21})),
            (std::vector<std::uint8_t>{0x81, 0x21}));
  EXPECT_EQ(bytes_of(encode(NmtMessage{NmtCommand::reset_communication, 0x21})),
            (std::vector<std::uint8_t>{0x82, 0x21}));
  const auto decoded = decode_nmt(make(0x000, {0x82, 0x21}));
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(*decoded, (NmtMessage{NmtCommand::reset_communication, 0x21}));
}

TEST(CanopenNmt, RefusesUnknownCommandsNodesAndLengths) {
  EXPECT_FALSE(decode_nmt(make(0x000, {0x03, 0x21})).ok());
  EXPECT_FALSE(decode_nmt(make(0x000, {0x01, 0x80})).ok());
  EXPECT_FALSE(decode_nmt(make(0x000, {0x01})).ok());
  EXPECT_FALSE(decode_nmt(make(0x001, {0x01, 0x21})).ok());
  const auto wrong = decode_nmt(make(0x000, {0x09, 0x21}));
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().message, "NMT command 0x09 is not one of 0x01, 0x02, 0x80, 0x81, 0x82");
}

TEST(CanopenHeartbeat, StateByteOn0x700PlusNode) {
  const CanFrame f = encode(Heartbeat{0x21, NmtState::operational});
  EXPECT_EQ(f.id, 0x721U);
  EXPECT_EQ(bytes_of(f), (std::vector<std::uint8_t>{0x05}));
  EXPECT_EQ(bytes_of(encode(Heartbeat{0x21, NmtState::boot_up})),
            (std::vector<std::uint8_t>{0x00}));
  EXPECT_EQ(bytes_of(encode(Heartbeat{0x21, NmtState::stopped})),
            (std::vector<std::uint8_t>{0x04}));
  EXPECT_EQ(bytes_of(encode(Heartbeat{0x21, NmtState::pre_operational})),
            (std::vector<std::uint8_t>{0x7F}));
  const auto decoded = decode_heartbeat(make(0x701, {0x7F}));
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(*decoded, (Heartbeat{1, NmtState::pre_operational}));
}

TEST(CanopenHeartbeat, RefusesUnknownStatesAndLengths) {
  EXPECT_FALSE(decode_heartbeat(make(0x721, {0x06})).ok());
  EXPECT_FALSE(decode_heartbeat(make(0x721, {0x85})).ok());  // a node-guarding toggle bit
  EXPECT_FALSE(decode_heartbeat(make(0x721, {})).ok());
  EXPECT_FALSE(decode_heartbeat(make(0x721, {0x05, 0x00})).ok());
  EXPECT_FALSE(decode_heartbeat(make(0x700, {0x05})).ok());
  EXPECT_FALSE(decode_heartbeat(make(0x621, {0x05})).ok());
}

TEST(CanopenSdo, ExpeditedDownloadCommandBytesBySize) {
  const std::vector<std::pair<std::uint8_t, std::uint8_t>> size_to_command = {
      {1, 0x2F}, {2, 0x2B}, {3, 0x27}, {4, 0x23}, {0, 0x22}};
  for (const auto& [size, command] : size_to_command) {
    const auto f = encode_sdo_request(0x21, SdoDownload{{0x2002, 0x00}, 0x0403'0201, size});
    ASSERT_TRUE(f.ok());
    EXPECT_EQ(f->id, 0x621U);
    EXPECT_EQ(f->len, 8);
    EXPECT_EQ(f->data[0], command) << "size " << int(size);
    EXPECT_EQ(f->data[1], 0x02);  // index low byte first
    EXPECT_EQ(f->data[2], 0x20);
    EXPECT_EQ(f->data[3], 0x00);
    // Bytes beyond the size are 0.
    const std::uint8_t n = size == 0 ? 4 : size;
    for (std::uint8_t i = 0; i < 4; ++i) EXPECT_EQ(f->data[4 + i], i < n ? i + 1 : 0);
  }
  const auto f = encode_sdo_request(0x21, SdoDownload{{0x2001, 0x00}, 75, 1});
  EXPECT_EQ(bytes_of(*f), (std::vector<std::uint8_t>{0x2F, 0x01, 0x20, 0x00, 75, 0, 0, 0}));
}

TEST(CanopenSdo, UploadOfDeviceTypeAsInTheSickTrace) {
  const auto request = encode_sdo_request(6, SdoUpload{{0x1000, 0}});
  ASSERT_TRUE(request.ok());
  EXPECT_EQ(request->id, 0x606U);
  EXPECT_EQ(bytes_of(*request), (std::vector<std::uint8_t>{0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  const auto reply =
      decode_sdo_response(make(0x586, {0x43, 0x00, 0x10, 0x00, 0x96, 0x01, 0x08, 0x00}));
  ASSERT_TRUE(reply.ok());
  EXPECT_EQ(std::get<SdoUploadReply>(*reply), (SdoUploadReply{{0x1000, 0}, 0x00080196, 4}));
}

TEST(CanopenSdo, ResponsesEncodeAsCiA301Says) {
  EXPECT_EQ(bytes_of(*encode_sdo_response(0x21, SdoDownloadAck{{0x2000, 0}})),
            (std::vector<std::uint8_t>{0x60, 0x00, 0x20, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(bytes_of(*encode_sdo_response(0x21, SdoUploadReply{{0x2001, 0}, 50, 1})),
            (std::vector<std::uint8_t>{0x4F, 0x01, 0x20, 0x00, 50, 0, 0, 0}));
  EXPECT_EQ(bytes_of(*encode_sdo_response(0x21, SdoUploadReply{{0x2003, 0}, 0xFF38, 2})),
            (std::vector<std::uint8_t>{0x4B, 0x03, 0x20, 0x00, 0x38, 0xFF, 0, 0}));
  EXPECT_EQ(bytes_of(*encode_sdo_response(0x21, SdoUploadReply{{0x1018, 1}, 0x5EA7, 4})),
            (std::vector<std::uint8_t>{0x43, 0x18, 0x10, 0x01, 0xA7, 0x5E, 0, 0}));
  EXPECT_EQ(encode_sdo_response(0x21, SdoDownloadAck{})->id, 0x5A1U);
}

TEST(CanopenSdo, AbortCarriesTheCodeLittleEndian) {
  const auto f = encode_sdo_response(0x21, SdoAbort{{0x2100, 0}, sdo_abort::kNoObject});
  EXPECT_EQ(bytes_of(*f),
            (std::vector<std::uint8_t>{0x80, 0x00, 0x21, 0x00, 0x00, 0x00, 0x02, 0x06}));
  const auto back = decode_sdo_response(*f);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(std::get<SdoAbort>(*back), (SdoAbort{{0x2100, 0}, 0x06020000}));
  const auto from_client = encode_sdo_request(0x21, SdoAbort{{0x2003, 0}, sdo_abort::kTimeout});
  EXPECT_EQ(bytes_of(*from_client),
            (std::vector<std::uint8_t>{0x80, 0x03, 0x20, 0x00, 0x00, 0x00, 0x04, 0x05}));
}

TEST(CanopenSdo, AbortTextsFollowCiA301) {
  EXPECT_EQ(abort_text(0x06020000), "object does not exist in the object dictionary");
  EXPECT_EQ(abort_text(0x06090011), "sub-index does not exist");
  EXPECT_EQ(abort_text(0x06010002), "attempt to write a read only object");
  EXPECT_EQ(abort_text(0x06090031), "value of parameter written too high");
  EXPECT_EQ(abort_text(0x08000022),
            "data cannot be transferred or stored to the application because of the present device "
            "state");
  EXPECT_EQ(abort_text(0x12345678), "unknown abort code");
  EXPECT_EQ(describe_abort(0x05040000), "SDO protocol timed out (0x05040000)");
}

TEST(CanopenSdo, RequestsRoundTrip) {
  const std::vector<SdoRequest> requests = {SdoDownload{{0x2000, 0}, 1, 1},
                                            SdoDownload{{0x1017, 0}, 100, 2},
                                            SdoDownload{{0x1016, 1}, 0x0001012C, 4},
                                            SdoDownload{{0x2002, 0}, 0xDEADBEEF, 0},
                                            SdoUpload{{0x1018, 4}},
                                            SdoAbort{{0x2001, 0}, 1}};
  for (const SdoRequest& r : requests) {
    const auto f = encode_sdo_request(0x21, r);
    ASSERT_TRUE(f.ok());
    const auto back = decode_sdo_request(*f);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(*back, r);
  }
}

TEST(CanopenSdo, DecodersRefuseWhatIsNotExpeditedOrNotEightBytes) {
  // Segmented initiate download (e = 0, s = 1): incompatible, so the server aborts 0x05040001.
  const auto segmented = decode_sdo_request(make(0x621, {0x21, 0x00, 0x20, 0x00, 10, 0, 0, 0}));
  ASSERT_FALSE(segmented.ok());
  EXPECT_EQ(segmented.error().code, ErrorCode::incompatible);
  const auto segment = decode_sdo_request(make(0x621, {0x00, 1, 2, 3, 4, 5, 6, 7}));
  ASSERT_FALSE(segment.ok());
  EXPECT_EQ(segment.error().code, ErrorCode::incompatible);
  const auto block = decode_sdo_request(make(0x621, {0xC0, 0, 0x20, 0, 0, 0, 0, 0}));
  ASSERT_FALSE(block.ok());
  EXPECT_EQ(block.error().code, ErrorCode::incompatible);
  const auto unknown = decode_sdo_request(make(0x621, {0xE0, 0, 0x20, 0, 0, 0, 0, 0}));
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code, ErrorCode::incompatible);
  const auto short_frame = decode_sdo_request(make(0x621, {0x40, 0x00, 0x20, 0x00}));
  ASSERT_FALSE(short_frame.ok());
  EXPECT_EQ(short_frame.error().code, ErrorCode::invalid_argument);
  EXPECT_EQ(short_frame.error().message,
            "SDO request frame 0x621: 4 data bytes, CiA 301 requires 8");
  EXPECT_FALSE(
      decode_sdo_response(make(0x621, {0x60, 0, 0x20, 0, 0, 0, 0, 0})).ok());  // wrong direction
  EXPECT_FALSE(
      decode_sdo_response(make(0x5A1, {0x41, 0, 0x20, 0, 8, 0, 0, 0})).ok());  // segmented upload
  EXPECT_FALSE(encode_sdo_request(0x21, SdoDownload{{0x2000, 0}, 0, 5}).ok());
  EXPECT_FALSE(encode_sdo_request(0, SdoUpload{{0x2000, 0}}).ok());
  const auto peek = peek_multiplexer(make(0x621, {0x21, 0x01, 0x20, 0x00, 10, 0, 0, 0}));
  ASSERT_TRUE(peek.ok());
  EXPECT_EQ(*peek, (Multiplexer{0x2001, 0}));
  EXPECT_FALSE(peek_multiplexer(make(0x621, {0x21, 0x01})).ok());
}

TEST(CanopenSdo, UploadReplyMasksBytesBeyondItsSize) {
  const auto reply =
      decode_sdo_response(make(0x5A1, {0x4F, 0x01, 0x20, 0x00, 42, 0xAA, 0xBB, 0xCC}));
  ASSERT_TRUE(reply.ok());
  EXPECT_EQ(std::get<SdoUploadReply>(*reply), (SdoUploadReply{{0x2001, 0}, 42, 1}));
}

TEST(CanopenEmcy, CodeRegisterAndManufacturerBytes) {
  const CanFrame f = encode(Emergency{0x21,
                                      emcy_code::kDeviceOverTemperature,
                                      error_register::kGeneric | error_register::kTemperature,
                                      {0x6E, 0x02, 0, 0, 0}});
  EXPECT_EQ(f.id, 0x0A1U);
  EXPECT_EQ(bytes_of(f), (std::vector<std::uint8_t>{0x10, 0x42, 0x09, 0x6E, 0x02, 0, 0, 0}));
  const auto back = decode_emergency(f);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->error_code, 0x4210);
  EXPECT_EQ(back->error_register, 0x09);
  EXPECT_EQ(back->manufacturer[0], 0x6E);
  EXPECT_EQ(emergency_text(0x4210), "excess temperature (device)");
  EXPECT_EQ(emergency_text(0x8130), "life guard error or heartbeat error");
  EXPECT_EQ(emergency_text(0x4310), "temperature");
  EXPECT_EQ(emergency_text(0x0000), "error reset or no error");
}

TEST(CanopenEmcy, SyncIsNotAnEmergency) {
  EXPECT_FALSE(decode_emergency(make(0x080, {})).ok());
  EXPECT_FALSE(decode_emergency(make(0x080, {0, 0, 0, 0, 0, 0, 0, 0})).ok());
  EXPECT_FALSE(decode_emergency(make(0x0A1, {0x10, 0x42, 0x09})).ok());
}

TEST(CanopenHeadStatus, SixBytesWithSignedTemperature) {
  HeadStatus s;
  s.node = 0x21;
  s.bits = status_bit::kLaserOn | status_bit::kLaserEnabled | status_bit::kHostHeard;
  s.error_register = 0;
  s.temperature_decidegrees = -55;  // -5.5 °C
  s.power_percent = 80;
  s.sequence = 7;
  const CanFrame f = encode(s);
  EXPECT_EQ(f.id, 0x1A1U);
  EXPECT_EQ(bytes_of(f), (std::vector<std::uint8_t>{0x07, 0x00, 0xC9, 0xFF, 80, 7}));
  const auto back = decode_head_status(f);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, s);
  EXPECT_NEAR(back->temperature_celsius(), -5.5, 1e-9);
  EXPECT_TRUE(back->laser_on());
  EXPECT_FALSE(decode_head_status(make(0x1A1, {0x20, 0, 0, 0, 0, 0})).ok());  // undefined bit
  EXPECT_FALSE(decode_head_status(make(0x1A1, {0x01, 0, 0, 0, 0})).ok());
}

// Random frames of every shape through every decoder: errors or values, never a crash (the
// sanitizer build checks the reads too).
TEST(CanopenDecoders, SurviveRandomFrames) {
  std::mt19937 random(6);
  std::uniform_int_distribution<int> byte(0, 255);
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    CanFrame f;
    f.id = static_cast<std::uint32_t>(random() % 0x900);
    f.extended = random() % 16 == 0;
    f.remote = random() % 16 == 0;
    f.fd = random() % 16 == 0;
    f.len = static_cast<std::uint8_t>(random() % 10);  // 9 is out of range for classic CAN
    for (auto& b : f.data) b = static_cast<std::uint8_t>(byte(random));
    accepted += decode_nmt(f).ok() + decode_heartbeat(f).ok() + decode_sdo_request(f).ok() +
                decode_sdo_response(f).ok() + decode_emergency(f).ok() +
                decode_head_status(f).ok() + peek_multiplexer(f).ok();
    (void)split_cob_id(f);
  }
  EXPECT_GT(accepted, 0);
}

}  // namespace
}  // namespace seamtrack::canopen

namespace seamtrack::laser_head {
namespace {

TEST(HeadObjects, DefaultsAreInRangeAndFitTheirType) {
  for (const ObjectInfo& o : kHeadObjects) {
    EXPECT_LE(o.min, o.default_value) << o.name;
    EXPECT_LE(o.default_value, o.max) << o.name;
    EXPECT_EQ(from_raw(o.type, to_raw(o.type, o.min)), o.min) << o.name;
    EXPECT_EQ(from_raw(o.type, to_raw(o.type, o.max)), o.max) << o.name;
    EXPECT_EQ(find_object(o.where), &o);
  }
}

TEST(HeadObjects, LookUpByIndexAndSubIndex) {
  ASSERT_NE(find_object(object::kLaserPower), nullptr);
  EXPECT_EQ(find_object(object::kLaserPower)->unit, "%");
  EXPECT_EQ(find_object({0x1018, 5}), nullptr);
  EXPECT_TRUE(has_index(0x1018));
  EXPECT_FALSE(has_index(0x2100));
  EXPECT_EQ(describe_object(object::kTemperature), "head temperature (0x2003:00)");
  EXPECT_EQ(describe_object({0x2100, 3}), "object 0x2100:03");
  EXPECT_EQ(from_raw(DataType::integer16, 0xFF38), -200);
  EXPECT_EQ(to_raw(DataType::integer16, -200), 0xFF38U);
  EXPECT_EQ(format_value(*find_object(object::kTemperature), 612), "61.2 °C");
  EXPECT_EQ(format_value(*find_object(object::kLaserPower), 60), "60 %");
  EXPECT_EQ(format_value(*find_object(object::kVendorId), kVendorId), "0x00005EA7");
  EXPECT_EQ(consumer_heartbeat_entry(0x01, 300), 0x0001012CU);
}

TEST(HeadObjects, TheReadmeShowsTheTable) {
  std::ifstream readme(SEAMTRACK_LASER_HEAD_README);
  ASSERT_TRUE(readme) << SEAMTRACK_LASER_HEAD_README;
  std::stringstream text;
  text << readme.rdbuf();
  EXPECT_NE(text.str().find(object_table_markdown()), std::string::npos)
      << "README.md's object table differs from head_objects.hpp; paste:\n"
      << object_table_markdown();
}

}  // namespace
}  // namespace seamtrack::laser_head
