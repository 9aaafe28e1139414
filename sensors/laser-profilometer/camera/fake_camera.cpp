#include "fake_camera.hpp"

#include <arpa/inet.h>
#include <arv.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <utility>

#include <fmt/format.h>

namespace seamtrack::laser_profilometer {
namespace {

constexpr std::string_view kSource = "fake camera";

Error xml_error(std::string_view missing) {
  return make_error(ErrorCode::incompatible,
                    fmt::format("the fake camera's GenICam XML (Aravis {}.{}.{}) has no {}: the "
                                "Line1/ExposureTime adjustment needs updating",
                                arv_get_major_version(), arv_get_minor_version(),
                                arv_get_micro_version(), missing),
                    std::string(kSource));
}

constexpr std::uint16_t kGvcpPort = 3956;

// Whether UDP `address`:3956 can be bound without SO_REUSEADDR: it cannot while any socket
// (another fake camera's, with or without SO_REUSEADDR) holds it. Errors other than "in use"
// are left to the camera to report.
bool gvcp_port_free(const std::string& address) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return true;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(kGvcpPort);
  if (::inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1) {
    ::close(fd);
    return true;
  }
  const bool in_use =
      ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 && errno == EADDRINUSE;
  ::close(fd);
  return !in_use;
}

}  // namespace

Result<std::string> adjust_fake_camera_xml(std::string xml) {
  // TriggerSource: the entry `Software` (value 1) becomes `Line1`.
  const std::size_t source = xml.find("<Enumeration Name=\"TriggerSource\"");
  if (source == std::string::npos) return xml_error("Enumeration TriggerSource");
  const std::size_t source_end = xml.find("</Enumeration>", source);
  const std::string software = "<EnumEntry Name=\"Software\"";
  const std::size_t entry = xml.find(software, source);
  if (entry == std::string::npos || entry > source_end)
    return xml_error("TriggerSource entry Software");
  xml.replace(entry, software.size(), "<EnumEntry Name=\"Line1\"");

  // ExposureTime: a second Float on the ExposureTimeAbs converter, listed beside it.
  const std::string abs_float = "<Float Name=\"ExposureTimeAbs\"";
  const std::size_t abs = xml.find(abs_float);
  if (abs == std::string::npos) return xml_error("Float ExposureTimeAbs");
  if (xml.find("ExposureTimeAbsConverter", abs) == std::string::npos)
    return xml_error("ExposureTimeAbsConverter");
  const std::size_t abs_end = xml.find("</Float>", abs);
  if (abs_end == std::string::npos) return xml_error("end of Float ExposureTimeAbs");
  const std::string alias =
      "\n\n\t<Float Name=\"ExposureTime\" NameSpace=\"Standard\">\n"
      "\t\t<Description>Exposure duration, in microseconds (SFNC name; the ExposureTimeAbs "
      "register).</Description>\n"
      "\t\t<pValue>ExposureTimeAbsConverter</pValue>\n"
      "\t\t<Min>10.0</Min>\n"
      "\t\t<Max>10000000.0</Max>\n"
      "\t\t<Unit>us</Unit>\n"
      "\t</Float>";
  xml.insert(abs_end + std::strlen("</Float>"), alias);
  const std::string listed = "<pFeature>ExposureTimeAbs</pFeature>";
  if (const std::size_t at = xml.find(listed); at != std::string::npos)
    xml.insert(at + listed.size(), "\n\t\t<pFeature>ExposureTime</pFeature>");
  return xml;
}

struct FakeCamera::State {
  Clock* clock = nullptr;
  FrameRenderer renderer;
  FakeCameraOptions options;
  std::string xml_path;
  ArvGvFakeCamera* gv = nullptr;
  ArvFakeCamera* fake = nullptr;  // owned by gv

  io::SimulatedTriggerLine* line = nullptr;
  io::SimulatedTriggerLine::ListenerId listener = 0;

  std::mutex mutex;
  std::condition_variable taken;           // the camera drew the pending trigger's frame
  std::deque<Timestamp> pending;           // trigger times not yet drawn, oldest first
  std::set<std::uint64_t> drops;           // accepted-trigger numbers whose frame is lost
  std::optional<std::uint64_t> drop_from;  // and every one from this on
  std::thread::id scratch_thread;          // filling a dropped frame's buffer: do not draw
  FakeCameraCounters counters;

  int lock_fd = -1;                // the host-wide turn (flock), held for the camera's lifetime
  int wake_fd = -1;                // UDP, connected to the camera's GVCP port: see wake()
  std::condition_variable queued;  // a trigger was queued, or the camera stops
  bool stopping = false;
  std::thread waker;  // wakes the camera's thread again while a trigger waits: see wake()

  ~State() {
    if (waker.joinable()) {
      {
        std::lock_guard lock(mutex);
        stopping = true;
      }
      queued.notify_all();
      taken.notify_all();
      waker.join();
    }
    if (gv) g_object_unref(gv);  // stops the camera's thread before the rest goes
    if (!xml_path.empty()) ::unlink(xml_path.c_str());
    if (lock_fd >= 0) ::close(lock_fd);  // releases the flock
    if (wake_fd >= 0) ::close(wake_fd);
  }

  static void fill(ArvBuffer* buffer, void* data, guint32 /*exposure_us*/, guint32 /*gain*/,
                   ArvPixelFormat format) {
    static_cast<State*>(data)->draw(buffer, format);
  }

  void draw(ArvBuffer* buffer, ArvPixelFormat format) {
    if (std::this_thread::get_id() == scratch_thread) return;
    Timestamp trigger_time;
    {
      std::lock_guard lock(mutex);
      if (!pending.empty()) {
        trigger_time = pending.front();
        pending.pop_front();
      } else {
        trigger_time = clock->now();  // free run
      }
    }
    guint32 width = 0;
    guint32 height = 0;
    arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_WIDTH, &width);
    arv_fake_camera_read_register(fake, ARV_FAKE_CAMERA_REGISTER_HEIGHT, &height);
    // arv_buffer_get_data() reports size 0 here; the buffer holds at least the payload.
    auto* pixels =
        static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, nullptr)));
    const std::size_t size = static_cast<std::size_t>(width) * height;
    const bool mono8 = format == ARV_PIXEL_FORMAT_MONO_8;
    if (pixels && mono8) {
      std::memset(pixels, 0, size);
      renderer(arv_buffer_get_frame_id(buffer), trigger_time, {pixels, size},
               static_cast<int>(width), static_cast<int>(height));
    }
    arv_buffer_set_timestamp(buffer, static_cast<guint64>(trigger_time.ns()));
    std::lock_guard lock(mutex);
    ++counters.frames;
    counters.unsupported += mono8 ? 0 : 1;
    taken.notify_all();
  }

  void on_edge(const io::Edge& edge) {
    if (edge.type != io::EdgeType::rising) return;
    const bool armed = arv_fake_camera_get_acquisition_status(fake) != 0 &&
                       arv_fake_camera_is_in_software_trigger_mode(fake);
    std::unique_lock lock(mutex);
    if (!armed) {
      ++counters.ignored;
      pending.clear();  // a trigger left from an earlier acquisition would be drawn late
      arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOFTWARE, 0);
      return;
    }
    if (!taken.wait_for(lock, options.busy_wait, [&] { return pending.empty(); })) {
      ++counters.busy;
      return;
    }
    const std::uint64_t number = counters.triggers++;
    if (drops.erase(number) > 0 || (drop_from && number >= *drop_from)) {
      ++counters.dropped;
      // The frame is made (its block ID is used up) but never sent. The camera's thread is idle:
      // it has drawn every earlier trigger.
      scratch_thread = std::this_thread::get_id();
      lock.unlock();
      ArvBuffer* scratch = arv_buffer_new_allocate(arv_fake_camera_get_payload(fake));
      arv_fake_camera_fill_buffer(fake, scratch, nullptr);
      g_object_unref(scratch);
      lock.lock();
      scratch_thread = {};
      return;
    }
    pending.push_back(edge.time);
    lock.unlock();
    arv_fake_camera_write_register(fake, ARV_FAKE_CAMERA_REGISTER_TRIGGER_SOFTWARE, 1);
    wake();
    queued.notify_one();
  }

  // Aravis 0.8.26's fake camera thread looks for a software trigger between polls of its GVCP
  // socket. It computes the poll's timeout as an unsigned difference, so when the next look is
  // already due the timeout wraps and, clamped, becomes 100 ms: a trigger then waits up to 100 ms
  // (measured: several times a second at a 1 kHz look rate). Any datagram on the GVCP port ends
  // that poll, and the thread, past its time, looks at once. The datagram is a GVCP READREG of the
  // version register (0x0000) without an acknowledge request; the camera's reply is read away.
  // One datagram per trigger can be taken by the poll just before a wrapped one, so the waker
  // sends another every 2 ms while a trigger is not drawn.
  void wake_loop() {
    std::unique_lock lock(mutex);
    for (;;) {
      queued.wait(lock, [&] { return stopping || !pending.empty(); });
      if (stopping) return;
      const std::uint64_t drawn = counters.frames;
      if (!taken.wait_for(lock, std::chrono::milliseconds(2),
                          [&] { return stopping || counters.frames != drawn; })) {
        lock.unlock();
        wake();
        lock.lock();
      }
    }
  }

  void wake() const {
    if (wake_fd < 0) return;
    std::uint8_t drain[64];
    while (::recv(wake_fd, drain, sizeof drain, MSG_DONTWAIT) > 0) {
    }
    static constexpr std::uint8_t kReadVersion[] = {0x42, 0x00, 0x00, 0x80, 0x00, 0x04,
                                                    0x00, 0x01, 0x00, 0x00, 0x00, 0x00};
    (void)::send(wake_fd, kReadVersion, sizeof kReadVersion, MSG_DONTWAIT);
  }
};

Result<std::unique_ptr<FakeCamera>> FakeCamera::start(Clock& clock, FrameRenderer renderer,
                                                      FakeCameraOptions options) {
  if (!renderer)
    return make_error(ErrorCode::invalid_argument, "no renderer: the camera has nothing to show",
                      std::string(kSource));
  // Fake cameras of this library take turns through a lock file (released by the kernel when a
  // process dies), so two test runs never race between the port check and the bind; the port
  // check catches every other holder (arv-fake-gv-camera, another program).
  const Timestamp give_up = Timestamp::now() + options.port_wait;
  const std::string lock_path =
      fmt::format("/tmp/seamtrack-fake-camera-{}.lock", options.interface_address);
  const int lock_fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (lock_fd < 0)
    return make_error(ErrorCode::io,
                      fmt::format("cannot open {}: {}", lock_path, std::strerror(errno)),
                      std::string(kSource));
  auto state = std::make_unique<State>();
  state->lock_fd = lock_fd;
  bool told = false;
  while (::flock(lock_fd, LOCK_EX | LOCK_NB) != 0 || !gvcp_port_free(options.interface_address)) {
    if (!told && options.on_wait && options.port_wait > Duration::zero()) {
      options.on_wait(fmt::format(
          "UDP {}:{} (GVCP) is in use by another fake camera or GigE Vision program on this "
          "host: waiting up to {} s for it",
          options.interface_address, kGvcpPort, options.port_wait.count() / 1000000000));
      told = true;
    }
    if (Timestamp::now() >= give_up)
      return make_error(
          ErrorCode::unavailable,
          fmt::format("cannot start the fake GigE Vision camera {}: UDP {}:{} (GVCP) is in use, by "
                      "another fake camera or GigE Vision program on this host (one at a time)",
                      options.serial, options.interface_address, kGvcpPort),
          std::string(kSource));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  state->clock = &clock;
  state->renderer = std::move(renderer);
  state->options = options;

  // The fake camera's own XML, adjusted, in a file the GV fake camera is started with.
  ArvFakeCamera* probe = arv_fake_camera_new("XMLPROBE");
  if (!probe)
    return make_error(ErrorCode::internal, "arv_fake_camera_new failed", std::string(kSource));
  std::size_t size = 0;
  const char* text = arv_fake_camera_get_genicam_xml(probe, &size);
  std::string xml = text ? std::string(text, size) : std::string();
  g_object_unref(probe);
  if (xml.empty()) return xml_error("text (arv_fake_camera_get_genicam_xml gave nothing)");
  auto adjusted = adjust_fake_camera_xml(std::move(xml));
  if (!adjusted) return adjusted.error();

  char path[] = "/tmp/seamtrack-fake-camera-XXXXXX.xml";
  const int fd = ::mkstemps(path, 4);
  if (fd < 0)
    return make_error(ErrorCode::io,
                      fmt::format("cannot create {}: {}", path, std::strerror(errno)),
                      std::string(kSource));
  state->xml_path = path;
  const bool written =
      ::write(fd, adjusted->data(), adjusted->size()) == static_cast<ssize_t>(adjusted->size());
  ::close(fd);
  if (!written)
    return make_error(ErrorCode::io, fmt::format("cannot write {}", path), std::string(kSource));

  state->gv = arv_gv_fake_camera_new_full(options.interface_address.c_str(), options.serial.c_str(),
                                          state->xml_path.c_str());
  if (!state->gv || !arv_gv_fake_camera_is_running(state->gv))
    return make_error(
        ErrorCode::unavailable,
        fmt::format("cannot start the fake GigE Vision camera {} on {}: is the address one "
                    "of this host's?",
                    options.serial, options.interface_address),
        std::string(kSource));
  state->fake = arv_gv_fake_camera_get_fake_camera(state->gv);
  arv_fake_camera_set_fill_pattern(state->fake, &State::fill, state.get());
  if (options.trigger_poll_hz > 0)
    arv_fake_camera_set_trigger_frequency(state->fake, options.trigger_poll_hz);
  state->wake_fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  sockaddr_in gvcp{};
  gvcp.sin_family = AF_INET;
  gvcp.sin_port = htons(kGvcpPort);
  if (state->wake_fd < 0 ||
      ::inet_pton(AF_INET, options.interface_address.c_str(), &gvcp.sin_addr) != 1 ||
      ::connect(state->wake_fd, reinterpret_cast<const sockaddr*>(&gvcp), sizeof gvcp) != 0)
    return make_error(ErrorCode::io,
                      fmt::format("fake camera {}: cannot open its wake-up socket: {}",
                                  options.serial, std::strerror(errno)),
                      std::string(kSource));
  state->waker = std::thread([raw = state.get()] { raw->wake_loop(); });
  return std::unique_ptr<FakeCamera>(new FakeCamera(std::move(state)));
}

FakeCamera::FakeCamera(std::unique_ptr<State> state) : state_(std::move(state)) {}

FakeCamera::~FakeCamera() {
  detach();
}

void FakeCamera::attach(io::SimulatedTriggerLine& line) {
  detach();
  state_->line = &line;
  State* state = state_.get();
  state_->listener = line.add_listener([state](const io::Edge& edge) { state->on_edge(edge); });
}

void FakeCamera::detach() {
  if (state_->line) state_->line->remove_listener(state_->listener);
  state_->line = nullptr;
}

void FakeCamera::drop_frame_of_trigger(std::uint64_t trigger) {
  std::lock_guard lock(state_->mutex);
  state_->drops.insert(trigger);
}

void FakeCamera::drop_frames_from_trigger(std::uint64_t trigger) {
  std::lock_guard lock(state_->mutex);
  state_->drop_from = trigger;
}

std::string FakeCamera::device_id() const {
  return "Aravis-Fake-" + state_->options.serial;
}
std::string FakeCamera::address() const {
  return state_->options.interface_address;
}

FakeCameraCounters FakeCamera::counters() const {
  std::lock_guard lock(state_->mutex);
  return state_->counters;
}

}  // namespace seamtrack::laser_profilometer
