// Reads what a shared library exports and needs from its ELF file, without loading it (so no code
// of the library runs): the conformance kit's export check, and the host's check of which
// libseamtrack a plugin is linked against, done before dlopen.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "seamtrack/error.hpp"

namespace seamtrack::host {

struct ElfLinkage {
  // Defined, default-visibility global, weak and unique symbols of .dynsym: what dlsym() can find.
  std::vector<std::string> exported;
  // DT_NEEDED entries: the sonames the library is linked against.
  std::vector<std::string> needed;
};

// ELF64 in native byte order; every offset is bounds-checked, since a library that the dynamic
// loader would accept may still carry broken section headers.
Result<ElfLinkage> read_elf_linkage(const std::filesystem::path& library);

// Whether a (mangled) symbol is a standard-library template instance that the compiler exports with
// default visibility even under -fvisibility=hidden (libstdc++ marks namespace std so).
bool is_standard_library_symbol(std::string_view mangled);

}  // namespace seamtrack::host
