// libFuzzer target for the HSES decoders (issue 5): any bytes through the request path of the
// controller (decode, check, every parser) and the reply path of the client (decode, every reply
// parser). A request that passes is re-encoded and must decode to the same request.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "hses_codec.hpp"

namespace {

using namespace seamtrack::yaskawa;

template <class... Messages>
void parse_every_request(const Request& request) {
  int accepted = 0;
  ((accepted += parse_request<Messages>(request).ok() ? 1 : 0), ...);
  if (accepted > 1) std::abort();  // one datagram, one meaning
}

template <class... Messages>
void parse_every_reply(const Reply& reply) {
  ((void)parse_reply(Messages{}, reply), ...);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  (void)check_request_datagram(bytes);
  if (auto request = decode_request(bytes)) {
    if (!check_request(*request))
      parse_every_request<StatusRead, AlarmRead, AlarmHistoryRead, PositionRead, VariableRead,
                          VariableWrite, PositionVariableRead, PositionVariableWrite, AlarmReset,
                          SwitchCommand, JobStart, JobSelect, CartesianMove, PulseMove, PluralRead,
                          PluralWrite>(*request);
    auto again = encode(*request);
    if (!again) std::abort();
    auto decoded = decode_request(*again);
    if (!decoded || !(*decoded == *request)) std::abort();
  }
  if (auto reply = decode_reply(bytes))
    parse_every_reply<StatusRead, AlarmRead, AlarmHistoryRead, PositionRead, VariableRead,
                      VariableWrite, PositionVariableRead, PositionVariableWrite, AlarmReset,
                      SwitchCommand, JobStart, JobSelect, CartesianMove, PulseMove, PluralRead,
                      PluralWrite>(*reply);
  (void)decode_position_block(bytes);
  return 0;
}
