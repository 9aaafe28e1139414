#include "seamtrack/host/elf_reader.hpp"

#include <elf.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

#include "seamtrack/abi.h"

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
  // The NUL-terminated string at a file offset, at most `limit` bytes, or "" when out of range.
  [[nodiscard]] std::string string_at_offset(std::uint64_t offset, std::uint64_t limit) const {
    if (offset >= bytes_.size()) return {};
    limit = std::min<std::uint64_t>(limit, bytes_.size() - offset);
    const char* start = bytes_.data() + offset;
    return std::string(start, strnlen(start, limit));
  }
  [[nodiscard]] const char* data() const { return bytes_.data(); }

 private:
  std::vector<char> bytes_;
};

}  // namespace

namespace {

// Maps a virtual address to a file offset through the PT_LOAD segments.
std::optional<std::uint64_t> file_offset(const std::vector<Elf64_Phdr>& segments,
                                         std::uint64_t vaddr) {
  for (const auto& p : segments)
    if (p.p_type == PT_LOAD && vaddr >= p.p_vaddr && vaddr - p.p_vaddr < p.p_filesz)
      return p.p_offset + (vaddr - p.p_vaddr);
  return std::nullopt;
}

std::string fixed_string(const char* chars, std::size_t capacity) {
  return std::string(chars, strnlen(chars, capacity));
}

void read_notes(const ElfFile& elf, const Elf64_Phdr& segment, ElfLinkage& out) {
  if (!elf.fits(segment.p_offset, segment.p_filesz)) return;
  const std::uint64_t align = segment.p_align == 8 ? 8 : 4;
  auto padded = [&](std::uint64_t n) { return (n + align - 1) / align * align; };
  std::uint64_t at = segment.p_offset;
  const std::uint64_t end = segment.p_offset + segment.p_filesz;
  while (at + sizeof(Elf64_Nhdr) <= end) {
    const auto header = elf.read<Elf64_Nhdr>(at);
    const std::uint64_t name_at = at + sizeof(Elf64_Nhdr);
    const std::uint64_t desc_at = name_at + padded(header.n_namesz);
    const std::uint64_t next = desc_at + padded(header.n_descsz);
    if (next > end || next <= at) return;
    constexpr std::size_t kNameSize = sizeof(SEAMTRACK_NOTE_NAME);
    constexpr std::size_t kDescSize =
        sizeof(seamtrack_version_note) - offsetof(seamtrack_version_note, abi_version);
    if (header.n_type == SEAMTRACK_NOTE_TYPE && header.n_namesz == kNameSize &&
        header.n_descsz >= kDescSize &&
        elf.string_at_offset(name_at, kNameSize) == SEAMTRACK_NOTE_NAME) {
      seamtrack_version_note note{};
      std::memcpy(&note.abi_version, elf.data() + desc_at, kDescSize);
      out.note = VersionNote{note.abi_version, note.api_version,
                             fixed_string(note.sdk_version, sizeof note.sdk_version),
                             fixed_string(note.plugin_name, sizeof note.plugin_name)};
    }
    at = next;
  }
}

void read_needed(const ElfFile& elf, const std::vector<Elf64_Phdr>& segments,
                 const Elf64_Phdr& dynamic, ElfLinkage& out) {
  if (!elf.fits(dynamic.p_offset, dynamic.p_filesz)) return;
  std::vector<std::uint64_t> needed;
  std::uint64_t strtab = 0, strsz = 0;
  for (std::uint64_t k = 0; k + sizeof(Elf64_Dyn) <= dynamic.p_filesz; k += sizeof(Elf64_Dyn)) {
    const auto entry = elf.read<Elf64_Dyn>(dynamic.p_offset + k);
    if (entry.d_tag == DT_NULL) break;
    if (entry.d_tag == DT_NEEDED) needed.push_back(entry.d_un.d_val);
    if (entry.d_tag == DT_STRTAB) strtab = entry.d_un.d_ptr;
    if (entry.d_tag == DT_STRSZ) strsz = entry.d_un.d_val;
  }
  const auto table = file_offset(segments, strtab);
  if (!table || !elf.fits(*table, strsz)) return;
  for (std::uint64_t offset : needed)
    if (offset < strsz) out.needed.push_back(elf.string_at_offset(*table + offset, strsz - offset));
}

}  // namespace

Result<ElfLinkage> read_elf_linkage(const std::filesystem::path& library) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(library, ec))
    return make_error(ErrorCode::not_found, "not a regular file", library.string());
  if (std::filesystem::file_size(library, ec) > (std::uintmax_t{512} << 20))
    return make_error(ErrorCode::invalid_argument, "larger than 512 MiB: not a plugin",
                      library.string());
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
  ElfLinkage out;

  // Program headers: needed libraries and notes.
  if (header.e_phentsize != sizeof(Elf64_Phdr) ||
      !elf.fits(header.e_phoff, std::uint64_t(header.e_phnum) * sizeof(Elf64_Phdr)))
    return bad("program headers out of range");
  std::vector<Elf64_Phdr> segments;
  for (std::size_t i = 0; i < header.e_phnum; ++i)
    segments.push_back(elf.read<Elf64_Phdr>(header.e_phoff + i * sizeof(Elf64_Phdr)));
  for (const auto& p : segments) {
    if (p.p_type == PT_NOTE) read_notes(elf, p, out);
    if (p.p_type == PT_DYNAMIC) read_needed(elf, segments, p, out);
  }

  // Section headers: the dynamic symbol table (absent in a stripped file: no exports listed).
  if (header.e_shoff == 0 || header.e_shnum == 0) return out;
  if (header.e_shentsize != sizeof(Elf64_Shdr) ||
      !elf.fits(header.e_shoff, std::uint64_t(header.e_shnum) * sizeof(Elf64_Shdr)))
    return bad("section headers out of range");
  auto section = [&](std::size_t i) {
    return elf.read<Elf64_Shdr>(header.e_shoff + i * sizeof(Elf64_Shdr));
  };
  for (std::size_t i = 0; i < header.e_shnum; ++i) {
    const Elf64_Shdr s = section(i);
    if (s.sh_type != SHT_DYNSYM) continue;
    if (s.sh_link >= header.e_shnum || !elf.fits(s.sh_offset, s.sh_size)) return bad("bad section");
    if (s.sh_entsize != sizeof(Elf64_Sym)) return bad("unexpected symbol size");
    const Elf64_Shdr strings = section(s.sh_link);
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
