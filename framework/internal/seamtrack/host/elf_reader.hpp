// Reads what a shared library exports and needs from its ELF file, without loading it (so no code
// of the library runs): the conformance kit's export check, and the host's check of which
// libseamtrack a plugin is linked against, done before dlopen.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "seamtrack/error.hpp"

namespace seamtrack::host {

// The contents of a plugin's version note (abi.h, seamtrack_version_note).
struct VersionNote {
  std::uint32_t abi_version = 0;
  std::uint32_t api_version = 0;
  std::string sdk_version;
  std::string plugin_name;
};

struct ElfLinkage {
  // Defined, default-visibility global, weak and unique symbols of .dynsym: what dlsym() can find.
  std::vector<std::string> exported;
  // DT_NEEDED entries (from the PT_DYNAMIC segment): the sonames the library is linked against.
  std::vector<std::string> needed;
  // The seamtrack version note (from the PT_NOTE segments), when the library has one.
  std::optional<VersionNote> note;
};

// ELF64 in native byte order. Needed libraries and notes come from the program headers (what the
// loader uses, present even in stripped files), exports from the section headers. Every offset is
// bounds-checked. Only regular files are read, and at most 512 MiB of them.
Result<ElfLinkage> read_elf_linkage(const std::filesystem::path& library);

// Whether a (mangled) symbol is a standard-library template instance that the compiler exports with
// default visibility even under -fvisibility=hidden (libstdc++ marks namespace std so).
bool is_standard_library_symbol(std::string_view mangled);

}  // namespace seamtrack::host
