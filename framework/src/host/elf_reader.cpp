#include "seamtrack/host/elf_reader.hpp"

#include <elf.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

namespace seamtrack::host {

namespace {

// Bounds-checked views into the file.
class ElfFile {
 public:
  explicit ElfFile(std::vector<char> bytes) : bytes_(std::move(bytes)) {}
  [[nodiscard]] bool fits(std::uint64_t offset, std::uint64_t size) const {
    return offset <= bytes_.size() && size <= bytes_.size() - offset;
  }
  template <class T>
  [[nodiscard]] T read(std::uint64_t offset) const {
    T value;
    std::memcpy(&value, bytes_.data() + offset, sizeof value);
    return value;
  }
  // The NUL-terminated string at `index` of a string table section, or "" when out of range.
  [[nodiscard]] std::string string_at(const Elf64_Shdr& table, std::uint64_t index) const {
    if (index >= table.sh_size || !fits(table.sh_offset, table.sh_size)) return {};
    const char* start = bytes_.data() + table.sh_offset + index;
    return std::string(start, strnlen(start, table.sh_size - index));
  }
  [[nodiscard]] std::size_t size() const { return bytes_.size(); }

 private:
  std::vector<char> bytes_;
};

}  // namespace

Result<ElfLinkage> read_elf_linkage(const std::filesystem::path& library) {
  std::ifstream in(library, std::ios::binary);
  if (!in) return make_error(ErrorCode::not_found, "cannot open the file", library.string());
  const ElfFile elf(
      std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()));
  auto bad = [&](std::string_view why) {
    return make_error(ErrorCode::invalid_argument,
                      fmt::format("not a readable ELF64 library: {}", why), library.string());
  };
  if (!elf.fits(0, sizeof(Elf64_Ehdr))) return bad("too short");
  const auto header = elf.read<Elf64_Ehdr>(0);
  if (std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0) return bad("no ELF magic");
  if (header.e_ident[EI_CLASS] != ELFCLASS64) return bad("not 64-bit");
  if (header.e_shentsize != sizeof(Elf64_Shdr) ||
      !elf.fits(header.e_shoff, std::uint64_t(header.e_shnum) * sizeof(Elf64_Shdr)))
    return bad("section headers out of range");
  auto section = [&](std::size_t i) {
    return elf.read<Elf64_Shdr>(header.e_shoff + i * sizeof(Elf64_Shdr));
  };
  ElfLinkage out;
  for (std::size_t i = 0; i < header.e_shnum; ++i) {
    const Elf64_Shdr s = section(i);
    if (s.sh_type != SHT_DYNSYM && s.sh_type != SHT_DYNAMIC) continue;
    if (s.sh_link >= header.e_shnum || !elf.fits(s.sh_offset, s.sh_size)) return bad("bad section");
    const Elf64_Shdr strings = section(s.sh_link);
    if (s.sh_type == SHT_DYNAMIC) {
      for (std::uint64_t k = 0; k + sizeof(Elf64_Dyn) <= s.sh_size; k += sizeof(Elf64_Dyn)) {
        const auto entry = elf.read<Elf64_Dyn>(s.sh_offset + k);
        if (entry.d_tag == DT_NULL) break;
        if (entry.d_tag == DT_NEEDED)
          out.needed.push_back(elf.string_at(strings, entry.d_un.d_val));
      }
      continue;
    }
    if (s.sh_entsize != sizeof(Elf64_Sym)) return bad("unexpected symbol size");
    for (std::uint64_t k = 0; k + sizeof(Elf64_Sym) <= s.sh_size; k += sizeof(Elf64_Sym)) {
      const auto sym = elf.read<Elf64_Sym>(s.sh_offset + k);
      const unsigned bind = ELF64_ST_BIND(sym.st_info);
      const bool visible_binding = bind == STB_GLOBAL || bind == STB_WEAK || bind == STB_GNU_UNIQUE;
      if (sym.st_shndx == SHN_UNDEF || !visible_binding ||
          ELF64_ST_VISIBILITY(sym.st_other) != STV_DEFAULT)
        continue;
      if (std::string name = elf.string_at(strings, sym.st_name); !name.empty())
        out.exported.push_back(std::move(name));
    }
  }
  return out;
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
  if (m.starts_with("Z"))
    m.remove_prefix(1);  // an entity local to a function: look at the function
  if (m.starts_with("N")) m.remove_prefix(1);
  while (!m.empty() && (m[0] == 'K' || m[0] == 'V' || m[0] == 'r' || m[0] == 'R' || m[0] == 'O'))
    m.remove_prefix(1);  // cv- and ref-qualifiers of a member function
  return m.starts_with("St") || m.starts_with("Sa") || m.starts_with("Ss") ||
         m.starts_with("9__gnu_cxx") || m.starts_with("10__cxxabiv1");
}

}  // namespace seamtrack::host
