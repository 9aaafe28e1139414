// Exporting a plugin: one line at namespace scope in one source file of the library,
//
//   SEAMTRACK_PLUGIN(MyRobot, "acme-robot", "1.2.0", "Acme", "Acme pose streamer", kParams)
//
// where MyRobot derives from exactly one of Sensor, RobotLink, Detector or Optimiser, is default
// constructible, kParams is a static array of ParamSpec (or {} for none), and the name is a string
// literal. The macro defines the library's single exported symbol, `seamtrack_plugin_descriptor`,
// create/destroy functions that never let an exception escape, and the version note of abi.h. Build
// the library with hidden visibility (the CMake helper seamtrack_add_plugin does) so that nothing
// else is exported.
#pragma once

#include <cstddef>
#include <cstring>
#include <exception>
#include <memory>
#include <span>
#include <type_traits>

#include "seamtrack/abi.h"
#include "seamtrack/component.hpp"
#include "seamtrack/params.hpp"
#include "seamtrack/version.hpp"

namespace seamtrack::detail {

inline void copy_error(char* buffer, std::size_t capacity, const char* message) noexcept {
  if (buffer == nullptr || capacity == 0) return;
  std::size_t n = std::strlen(message);
  if (n >= capacity) n = capacity - 1;
  std::memcpy(buffer, message, n);
  buffer[n] = '\0';
}

template <class T>
void* create_instance(const seamtrack_create_context* context, char* error,
                      std::size_t capacity) noexcept {
  try {
    std::unique_ptr<Component> instance = std::make_unique<T>();
    if (context != nullptr) instance->attach(*context);
    return instance.release();
  } catch (const std::exception& e) {
    copy_error(error, capacity, e.what());
  } catch (...) {
    copy_error(error, capacity, "unknown exception in the plugin's constructor");
  }
  return nullptr;
}

inline void destroy_instance(void* instance) noexcept {
  // The instance is deleted by the plugin's own code, so its allocator frees it.
  delete static_cast<Component*>(instance);
}

template <class T>
constexpr seamtrack_descriptor make_descriptor(const char* name, const char* version,
                                               const char* vendor, const char* description,
                                               std::span<const ParamSpec> params) {
  static_assert(std::is_base_of_v<Component, T>, "a plugin class derives from a kind interface");
  static_assert(std::is_default_constructible_v<T>, "a plugin class is default constructible");
  return seamtrack_descriptor{
      .struct_size = sizeof(seamtrack_descriptor),
      .abi_version = SEAMTRACK_ABI_VERSION,
      .api_version = SEAMTRACK_API_VERSION,
      .kind = static_cast<std::uint32_t>(T::kind),
      .name = name,
      .sdk_version = SEAMTRACK_SDK_VERSION,
      .vendor = vendor,
      .plugin_version = version,
      .compiler = SEAMTRACK_COMPILER,
      .stdlib_tag = SEAMTRACK_STDLIB_TAG,
      .description = description,
      .params = params.data(),
      .param_count = static_cast<std::uint32_t>(params.size()),
      .create = &create_instance<T>,
      .destroy = &destroy_instance,
  };
}

}  // namespace seamtrack::detail

// The version note of abi.h, in its own section; `plugin_name` must be a string literal.
#define SEAMTRACK_VERSION_NOTE(plugin_name, abi, api, sdk)                               \
  extern "C" {                                                                           \
  __attribute__((                                                                        \
      section(".note.seamtrack"), used,                                                  \
      aligned(4))) static const seamtrack_version_note seamtrack_plugin_version_note = { \
      sizeof(SEAMTRACK_NOTE_NAME),                                                       \
      sizeof(seamtrack_version_note) - offsetof(seamtrack_version_note, abi_version),    \
      SEAMTRACK_NOTE_TYPE,                                                               \
      SEAMTRACK_NOTE_NAME,                                                               \
      (abi),                                                                             \
      (api),                                                                             \
      sdk,                                                                               \
      plugin_name};                                                                      \
  }

#define SEAMTRACK_PLUGIN(Class, name, version, vendor, description, params)                     \
  extern "C" SEAMTRACK_PLUGIN_EXPORT const seamtrack_descriptor* seamtrack_plugin_descriptor(   \
      std::uint32_t /*host_abi*/, std::uint32_t /*host_api*/) {                                 \
    static const seamtrack_descriptor descriptor = ::seamtrack::detail::make_descriptor<Class>( \
        name, version, vendor, description, std::span<const ::seamtrack::ParamSpec>(params));   \
    return &descriptor;                                                                         \
  }                                                                                             \
  SEAMTRACK_VERSION_NOTE(name, SEAMTRACK_ABI_VERSION, SEAMTRACK_API_VERSION, SEAMTRACK_SDK_VERSION)
