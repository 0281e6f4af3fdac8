// libFuzzer target: decodeEventPacket must reject any malformed buffer with
// an error line and never read out of bounds; whatever it accepts must
// survive a round trip through encodeEventPacket.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "e2vins/event_frontend/event_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  e2vins::EventPacket packet;
  std::string error;
  if (!e2vins::decodeEventPacket(data, size, &packet, &error)) {
    if (error.empty()) std::abort();  // a refusal must say why
    return 0;
  }
  const std::vector<uint8_t> again = e2vins::encodeEventPacket(packet);
  e2vins::EventPacket decoded;
  if (!e2vins::decodeEventPacket(again.data(), again.size(), &decoded, &error)) std::abort();
  if (decoded.events.size() != packet.events.size() || decoded.width != packet.width ||
      decoded.height != packet.height || decoded.frame_id != packet.frame_id)
    std::abort();
  return 0;
}
