// Reads the dynamic symbol table of a shared library without loading it, to tell what it exports.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "seamtrack/error.hpp"

namespace seamtrack::host {

// Names of the defined, default-visibility global and weak symbols in .dynsym (ELF64, native
// byte order), i.e. what dlsym() could find in the library.
Result<std::vector<std::string>> exported_symbols(const std::filesystem::path& library);

// Whether a (mangled) symbol is a standard-library template instance that the compiler exports with
// default visibility even under -fvisibility=hidden (libstdc++ marks namespace std so).
bool is_standard_library_symbol(std::string_view mangled);

}  // namespace seamtrack::host
