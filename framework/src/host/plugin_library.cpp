#include "seamtrack/host/plugin_library.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "seamtrack/host/elf_reader.hpp"
#include "seamtrack/version.hpp"

namespace seamtrack::host {
namespace {

// What every ABI's descriptor starts with, and the size of the ABI 1 / API 1 layout (later APIs
// only append).
constexpr std::size_t kFrozenPrefixSize =
    offsetof(seamtrack_descriptor, sdk_version) + sizeof(char*);
constexpr std::size_t kMinDescriptorSize = offsetof(seamtrack_descriptor, destroy) + sizeof(void*);

std::string text(const char* s) {
  return s != nullptr ? std::string(s) : std::string();
}

bool is_valid_param_name(std::string_view name) {
  if (name.empty() || name.size() > 64 || name[0] < 'a' || name[0] > 'z') return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

std::vector<std::string> split_choices(const char* choices) {
  std::vector<std::string> out;
  if (choices == nullptr) return out;
  std::string_view rest(choices);
  while (!rest.empty()) {
    auto bar = rest.find('|');
    out.emplace_back(rest.substr(0, bar));
    if (bar == std::string_view::npos) break;
    rest.remove_prefix(bar + 1);
  }
  return out;
}

// Checks one declared parameter and copies it; an error names the parameter and what is wrong.
Result<ParamInfo> read_param(const seamtrack_param_spec& spec, std::size_t index) {
  auto fail = [&](std::string what) -> Error {
    return make_error(ErrorCode::incompatible, fmt::format("parameter #{} `{}` in the schema: {}",
                                                           index, text(spec.name), what));
  };
  if (spec.name == nullptr || !is_valid_param_name(spec.name))
    return fail("the name must match [a-z][a-z0-9_]* (at most 64 characters)");
  if (spec.type < SEAMTRACK_PARAM_BOOL || spec.type > SEAMTRACK_PARAM_NUMBER_LIST)
    return fail(fmt::format("unknown type {}", spec.type));
  if (spec.description == nullptr || spec.description[0] == '\0')
    return fail("a description is required");
  if (std::isnan(spec.minimum) || std::isnan(spec.maximum) || spec.minimum > spec.maximum)
    return fail(fmt::format("invalid range [{}, {}]", spec.minimum, spec.maximum));

  if (spec.has_default != 0) {
    // Checked before default_value() converts it: a NaN or huge integer default would be an
    // undefined conversion, a null list a null dereference.
    const bool bounded = spec.default_number >= spec.minimum && spec.default_number <= spec.maximum;
    switch (spec.type) {
      case SEAMTRACK_PARAM_INTEGER:
        if (std::isfinite(spec.default_number) &&
            spec.default_number != std::floor(spec.default_number))
          return fail(
              fmt::format("the default {} of an integer is not integral", spec.default_number));
        if (std::isfinite(spec.default_number) && std::abs(spec.default_number) > 9.0e15)
          return fail(
              fmt::format("the default {} does not fit an integer exactly", spec.default_number));
        [[fallthrough]];
      case SEAMTRACK_PARAM_NUMBER:
        if (!std::isfinite(spec.default_number) || !bounded)
          return fail(fmt::format("the default {} is outside its range [{}, {}]",
                                  spec.default_number, spec.minimum, spec.maximum));
        break;
      case SEAMTRACK_PARAM_STRING:
        if (spec.default_string == nullptr) return fail("a string default must not be null");
        if (const auto choices = split_choices(spec.choices);
            !choices.empty() &&
            std::find(choices.begin(), choices.end(), spec.default_string) == choices.end())
          return fail(fmt::format("the default \"{}\" is not one of its choices {}",
                                  spec.default_string, text(spec.choices)));
        break;
      case SEAMTRACK_PARAM_NUMBER_LIST:
        if (spec.default_list_size > 0 && spec.default_list == nullptr)
          return fail("the default list is null but has elements");
        if (spec.list_size != 0 && spec.default_list_size != spec.list_size)
          return fail(fmt::format("the default has {} elements, the list needs {}",
                                  spec.default_list_size, spec.list_size));
        for (std::uint32_t i = 0; i < spec.default_list_size; ++i)
          if (!std::isfinite(spec.default_list[i]) || spec.default_list[i] < spec.minimum ||
              spec.default_list[i] > spec.maximum)
            return fail(fmt::format("default element {} = {} is outside its range [{}, {}]", i,
                                    spec.default_list[i], spec.minimum, spec.maximum));
        break;
      default:
        break;  // bool: any number reads as true or false
    }
  }
  ParamInfo p;
  p.name = spec.name;
  p.type = static_cast<ParamType>(spec.type);
  p.unit = text(spec.unit);
  p.required = spec.has_default == 0;
  p.minimum = spec.minimum;
  p.maximum = spec.maximum;
  p.list_size = spec.list_size;
  p.choices = split_choices(spec.choices);
  p.description = spec.description;
  if (!p.required) p.default_value = default_value(spec);
  return p;
}

// The ABI and API rules, shared by the version note (read before dlopen) and the descriptor.
std::optional<Error> check_versions(std::uint32_t abi, std::uint32_t api, const std::string& sdk,
                                    const std::filesystem::path& file) {
  const HostVersion host = host_version();
  if (abi != host.abi_version)
    return make_error(ErrorCode::incompatible,
                      fmt::format("plugin ABI {} (built against SDK {}) does not match host ABI {} "
                                  "(SDK {}): rebuild the plugin against seamtrack SDK {}",
                                  abi, sdk, host.abi_version, host.sdk_version, host.sdk_version),
                      file.string());
  if (api > host.api_version)
    return make_error(
        ErrorCode::incompatible,
        fmt::format("plugin needs API {} (built against SDK {}) but this host provides "
                    "API {} (SDK {}): upgrade seamtrack, or rebuild the plugin against "
                    "SDK {}",
                    api, sdk, host.api_version, host.sdk_version, host.sdk_version),
        file.string());
  return std::nullopt;
}

// Every check of the handshake, in the order a vendor would want to hear about them.
Result<PluginInfo> read_descriptor(const seamtrack_descriptor& d,
                                   const std::filesystem::path& file) {
  const HostVersion host = host_version();
  auto refuse = [&](ErrorCode code, std::string message) -> Error {
    return make_error(code, std::move(message), file.string());
  };
  // The frozen prefix first: nothing after it may be read before the ABI is known to match.
  if (d.struct_size < kFrozenPrefixSize)
    return refuse(ErrorCode::incompatible,
                  fmt::format("descriptor is {} bytes, smaller than the {} every seamtrack ABI "
                              "starts with: not a seamtrack descriptor, or a corrupt one",
                              d.struct_size, kFrozenPrefixSize));
  const std::string sdk = text(d.sdk_version);
  if (d.abi_version != host.abi_version)
    return *check_versions(d.abi_version, d.api_version, sdk, file);
  if (d.struct_size < kMinDescriptorSize)
    return refuse(
        ErrorCode::incompatible,
        fmt::format("descriptor is {} bytes, ABI {} needs at least {} (built against SDK "
                    "{}): rebuild the plugin against seamtrack SDK {}",
                    d.struct_size, host.abi_version, kMinDescriptorSize, sdk, host.sdk_version));
  if (auto e = check_versions(d.abi_version, d.api_version, sdk, file)) return *e;
  if (text(d.stdlib_tag) != host.stdlib_tag)
    return refuse(
        ErrorCode::incompatible,
        fmt::format("plugin uses the standard library `{}` ({}) but the host uses `{}` "
                    "({}): rebuild the plugin with the host's standard library",
                    text(d.stdlib_tag), text(d.compiler), host.stdlib_tag, host.compiler));
  if (d.kind < SEAMTRACK_KIND_SENSOR || d.kind > SEAMTRACK_KIND_OPTIMISER)
    return refuse(ErrorCode::incompatible,
                  fmt::format("plugin declares unknown kind {} (this host knows sensor=1, "
                              "robot-link=2, detector=3, optimiser=4): rebuild it against SDK {}",
                              d.kind, host.sdk_version));
  if (d.name == nullptr || !is_valid_plugin_name(d.name))
    return refuse(
        ErrorCode::invalid_argument,
        fmt::format("plugin name \"{}\" is not allowed: a name is not a path; use letters, "
                    "digits, '-', '_' and '.' (at most 64, not starting with '.')",
                    text(d.name)));
  if (d.create == nullptr || d.destroy == nullptr)
    return refuse(ErrorCode::incompatible,
                  "descriptor has no create or destroy function: export the plugin with "
                  "SEAMTRACK_PLUGIN() from <seamtrack/plugin.hpp>");
  if (d.param_count > 0 && d.params == nullptr)
    return refuse(ErrorCode::incompatible,
                  "descriptor declares parameters but their table is null");

  PluginInfo info;
  info.file = file;
  info.name = d.name;
  info.kind = static_cast<Kind>(d.kind);
  info.vendor = text(d.vendor);
  info.version = text(d.plugin_version);
  info.sdk_version = sdk;
  info.compiler = text(d.compiler);
  info.stdlib_tag = text(d.stdlib_tag);
  info.description = text(d.description);
  info.abi_version = d.abi_version;
  info.api_version = d.api_version;
  std::set<std::string, std::less<>> seen;
  for (std::uint32_t i = 0; i < d.param_count; ++i) {
    auto param = read_param(d.params[i], i);
    if (!param) return refuse(ErrorCode::incompatible, param.error().message);
    if (!seen.insert(param->name).second)
      return refuse(ErrorCode::incompatible,
                    fmt::format("parameter `{}` is declared twice in the schema", param->name));
    info.params.push_back(std::move(param).value());
  }
  return info;
}

// The name from the frozen prefix, or "" when the descriptor is too short to have one.
std::string frozen_name(const seamtrack_descriptor& d) {
  return d.struct_size >= kFrozenPrefixSize ? text(d.name) : std::string();
}

// Finds and calls the descriptor function; the call is plugin code, so it is guarded too.
Result<const seamtrack_descriptor*> descriptor_of(void* handle, const std::filesystem::path& file) {
  void* symbol = dlsym(handle, SEAMTRACK_DESCRIPTOR_SYMBOL);
  if (symbol == nullptr)
    return make_error(ErrorCode::not_found,
                      fmt::format("not a seamtrack plugin: it does not export `{}`; export one "
                                  "with SEAMTRACK_PLUGIN() from <seamtrack/plugin.hpp>",
                                  SEAMTRACK_DESCRIPTOR_SYMBOL),
                      file.string());
  seamtrack_descriptor_fn get_descriptor = nullptr;
  std::memcpy(&get_descriptor, &symbol, sizeof symbol);  // object pointer to function pointer
  const seamtrack_descriptor* descriptor = nullptr;
  try {
    descriptor = get_descriptor(SEAMTRACK_ABI_VERSION, SEAMTRACK_API_VERSION);
  } catch (...) {
    return make_error(
        ErrorCode::plugin_failure,
        fmt::format("`{}` threw instead of returning the descriptor", SEAMTRACK_DESCRIPTOR_SYMBOL),
        file.string());
  }
  if (descriptor == nullptr)
    return make_error(
        ErrorCode::incompatible,
        fmt::format("`{}` returned no descriptor for host ABI {} / API {}",
                    SEAMTRACK_DESCRIPTOR_SYMBOL, SEAMTRACK_ABI_VERSION, SEAMTRACK_API_VERSION),
        file.string());
  return descriptor;
}

// What the ELF file says, before dlopen runs any code of the library: a plugin linked against
// another ABI's libseamtrack would fail to load with only "cannot open shared object file", and a
// plugin of a newer API might call a function this host lacks. Both are refused here, naming both
// versions. A file that is not a readable ELF library is left for dlopen to explain.
std::optional<Error> check_file(const std::filesystem::path& file, std::string* refused_name) {
  auto elf = read_elf_linkage(file);
  if (!elf) return std::nullopt;
  if (elf->note && refused_name != nullptr) *refused_name = elf->note->plugin_name;
  for (const auto& needed : elf->needed)
    if (needed.starts_with("libseamtrack.so") && needed != SEAMTRACK_SONAME)
      return make_error(ErrorCode::incompatible,
                        fmt::format("plugin is linked against {}, but this host is {} (ABI {}, "
                                    "SDK {}): rebuild the plugin against seamtrack SDK {}",
                                    needed, SEAMTRACK_SONAME, SEAMTRACK_ABI_VERSION,
                                    SEAMTRACK_SDK_VERSION, SEAMTRACK_SDK_VERSION),
                        file.string());
  if (elf->note)
    return check_versions(elf->note->abi_version, elf->note->api_version, elf->note->sdk_version,
                          file);
  return std::nullopt;
}

}  // namespace

const ParamInfo* PluginInfo::find_param(std::string_view param_name) const {
  for (const auto& p : params)
    if (p.name == param_name) return &p;
  return nullptr;
}

HostVersion host_version() noexcept {
  return HostVersion{SEAMTRACK_ABI_VERSION, SEAMTRACK_API_VERSION, SEAMTRACK_SDK_VERSION,
                     SEAMTRACK_STDLIB_TAG, SEAMTRACK_COMPILER};
}

bool is_valid_plugin_name(std::string_view name) noexcept {
  if (name.empty() || name.size() > 64 || name[0] == '.') return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    if (!ok) return false;
  }
  return name.find("..") == std::string_view::npos;
}

Result<std::shared_ptr<PluginLibrary>> PluginLibrary::open(const std::filesystem::path& given,
                                                           std::string* refused_name) {
  // Absolute, so that dlopen never searches the loader path for a bare file name.
  const std::filesystem::path file = std::filesystem::absolute(given).lexically_normal();
  if (auto e = check_file(file, refused_name)) return *e;
  // RTLD_NOW: a missing symbol fails here, at start-up, not in the middle of a weld.
  // RTLD_LOCAL: two plugins may carry private copies of the same helper without clashing.
  dlerror();
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* reason = dlerror();
    return make_error(
        ErrorCode::incompatible,
        fmt::format("cannot be loaded: {}", reason != nullptr ? reason : "unknown reason"),
        file.string());
  }
  auto descriptor = descriptor_of(handle, file);
  if (!descriptor) {
    dlclose(handle);
    return std::move(descriptor).error();
  }
  auto info = read_descriptor(**descriptor, file);
  if (!info) {
    if (refused_name != nullptr) *refused_name = frozen_name(**descriptor);
    dlclose(handle);
    return std::move(info).error();
  }
  return std::shared_ptr<PluginLibrary>(
      new PluginLibrary(handle, *descriptor, std::move(info).value()));
}

PluginLibrary::PluginLibrary(void* handle, const seamtrack_descriptor* descriptor, PluginInfo info)
    : handle_(handle), descriptor_(descriptor), info_(std::move(info)) {}

PluginLibrary::~PluginLibrary() {
  if (handle_ != nullptr) dlclose(handle_);
}

}  // namespace seamtrack::host
