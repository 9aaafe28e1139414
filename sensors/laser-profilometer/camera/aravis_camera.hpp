// A GenICam camera (GigE Vision or USB3 Vision) through Aravis 0.8, set up with SFNC features:
// TriggerSelector=FrameStart, TriggerMode=On, TriggerSource=Line1, ExposureTime (ExposureTimeAbs
// on older GigE models), Width/Height/OffsetX/OffsetY, PixelFormat=Mono8. Errors name the camera
// and the feature; GLib objects never outlive their owner.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "camera.hpp"

namespace seamtrack::laser_profilometer {

struct AravisCameraOptions {
  // A device ID ("Aravis-Fake-LASER01", "Basler-21234567"), an IP address, or empty for the first
  // camera found.
  std::string device;
  // GigE Vision stream settings (ignored for USB3 Vision). The packet socket (PF_PACKET) receiver
  // gets no frames on loopback, so it is off unless asked for.
  bool packet_socket = false;
  // SO_RCVBUF of the stream socket; 0 lets Aravis size it to the payload. The kernel caps it at
  // net.core.rmem_max.
  std::size_t socket_buffer_bytes = 4 << 20;
  int packet_size = 0;               // GevSCPSPacketSize in bytes; 0 keeps the camera's
  std::int64_t packet_delay_ns = 0;  // GevSCPD, inter-packet delay; 0 keeps the camera's
  bool packet_resend = true;         // ask the camera to resend missing packets
};

class AravisCamera final : public Camera {
 public:
  // Opens the camera (not yet configured). The error names the device and lists the cameras found.
  static Result<std::unique_ptr<AravisCamera>> open(const AravisCameraOptions& options);
  ~AravisCamera() override;  // stops acquisition

  Status configure(const CameraSettings& settings) override;
  [[nodiscard]] Result<CameraSettings> read_back() override;
  Status start() override;
  Status stop() override;
  Result<std::optional<Frame>> next_frame(Timestamp deadline) override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] CameraCounters counters() const override;

  // Raw GenICam features, for diagnostics and tests; errors name the feature.
  [[nodiscard]] Result<std::string> feature_string(const std::string& name);
  [[nodiscard]] Result<std::int64_t> feature_integer(const std::string& name);
  [[nodiscard]] Result<double> feature_float(const std::string& name);
  [[nodiscard]] bool has_feature(const std::string& name);

  struct State;  // Aravis objects, kept out of this header

 private:
  explicit AravisCamera(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace seamtrack::laser_profilometer
