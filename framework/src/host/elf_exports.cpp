#include "seamtrack/host/elf_exports.hpp"

#include <elf.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

namespace seamtrack::host {

Result<std::vector<std::string>> exported_symbols(const std::filesystem::path& library) {
  std::ifstream in(library, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto bad = [&](std::string_view why) {
    return make_error(ErrorCode::invalid_argument, fmt::format("not a readable ELF64 library: {}", why),
                      library.string());
  };
  if (bytes.size() < sizeof(Elf64_Ehdr)) return bad("too short");
  Elf64_Ehdr header;
  std::memcpy(&header, bytes.data(), sizeof header);
  if (std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0) return bad("no ELF magic");
  if (header.e_ident[EI_CLASS] != ELFCLASS64) return bad("not 64-bit");
  if (header.e_shentsize != sizeof(Elf64_Shdr)) return bad("unexpected section header size");
  const std::size_t table_end = header.e_shoff + std::size_t(header.e_shnum) * sizeof(Elf64_Shdr);
  if (header.e_shoff == 0 || table_end > bytes.size()) return bad("section headers out of range");
  auto section = [&](std::size_t i) {
    Elf64_Shdr s;
    std::memcpy(&s, bytes.data() + header.e_shoff + i * sizeof(Elf64_Shdr), sizeof s);
    return s;
  };
  std::vector<std::string> names;
  for (std::size_t i = 0; i < header.e_shnum; ++i) {
    const Elf64_Shdr symtab = section(i);
    if (symtab.sh_type != SHT_DYNSYM) continue;
    if (symtab.sh_link >= header.e_shnum) return bad("bad string table link");
    const Elf64_Shdr strtab = section(symtab.sh_link);
    if (symtab.sh_offset + symtab.sh_size > bytes.size() ||
        strtab.sh_offset + strtab.sh_size > bytes.size() || symtab.sh_entsize != sizeof(Elf64_Sym))
      return bad("symbol table out of range");
    for (std::size_t k = 0; k < symtab.sh_size / sizeof(Elf64_Sym); ++k) {
      Elf64_Sym sym;
      std::memcpy(&sym, bytes.data() + symtab.sh_offset + k * sizeof(Elf64_Sym), sizeof sym);
      const unsigned bind = ELF64_ST_BIND(sym.st_info);
      const bool visible_binding = bind == STB_GLOBAL || bind == STB_WEAK || bind == STB_GNU_UNIQUE;
      if (sym.st_shndx == SHN_UNDEF || !visible_binding ||
          ELF64_ST_VISIBILITY(sym.st_other) != STV_DEFAULT || sym.st_name >= strtab.sh_size)
        continue;
      const char* name = bytes.data() + strtab.sh_offset + sym.st_name;
      names.emplace_back(name, strnlen(name, strtab.sh_size - sym.st_name));
    }
  }
  return names;
}

bool is_standard_library_symbol(std::string_view m) {
  if (!m.starts_with("_Z")) return false;
  m.remove_prefix(2);
  // Special names: typeinfo (TI), its name (TS), vtable (TV), guard variables (GV), TLS wrappers.
  for (std::string_view special : {"TI", "TS", "TV", "GV", "TH", "TW"})
    if (m.starts_with(special)) {
      m.remove_prefix(special.size());
      break;
    }
  // The global allocation functions (operator new/delete and their placement forms).
  for (std::string_view op : {"nw", "na", "dl", "da"})
    if (m.starts_with(op)) return true;
  if (m.starts_with("Z")) m.remove_prefix(1);  // an entity local to a function: look at the function
  if (m.starts_with("N")) m.remove_prefix(1);
  while (!m.empty() && (m[0] == 'K' || m[0] == 'V' || m[0] == 'r' || m[0] == 'R' || m[0] == 'O'))
    m.remove_prefix(1);  // cv- and ref-qualifiers of a member function
  return m.starts_with("St") || m.starts_with("Sa") || m.starts_with("Ss") ||
         m.starts_with("9__gnu_cxx") || m.starts_with("10__cxxabiv1");
}

}  // namespace seamtrack::host
