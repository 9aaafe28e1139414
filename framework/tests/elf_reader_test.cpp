#include "seamtrack/host/elf_reader.hpp"

#include <fstream>

#include <gtest/gtest.h>

#include "seamtrack/version.hpp"

namespace seamtrack::host {
namespace {

TEST(StandardLibrarySymbols, TemplateInstancesOfStdAreRecognised) {
  for (const char* s :
       {"_ZNSt6vectorIdSaIdEE17_M_realloc_insertIJRKdEEEvN9__gnu_cxx17__normal_"
        "iteratorIPdS1_EEDpOT_",
        "_ZTISt18bad_variant_access", "_ZTVSt18bad_variant_access", "_ZNKSt5ctypeIcE8do_widenEc",
        "_ZnwmPv", "_ZdlPvm", "_ZNRSt8__detail9__variant14_UninitializedIdLb1EE6_M_getEv",
        "_ZZNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEE12_M_constructIPcEEvT_"
        "S7_St20forward_iterator_tagEN6_GuardD1Ev",
        "_ZSt18generate_canonicalIdLm53ESt23mersenne_twister_engineImLm64EEET_RT1_"})
    EXPECT_TRUE(is_standard_library_symbol(s)) << s;
}

TEST(StandardLibrarySymbols, OwnSymbolsAreNot) {
  for (const char* s : {"seamtrack_plugin_descriptor",
                        "_ZN9seamtrack9Component6attachERK24seamtrack_"
                        "create_context",
                        "_ZTIN12_GLOBAL__N_113FixtureRobotE", "helper"})
    EXPECT_FALSE(is_standard_library_symbol(s)) << s;
}

TEST(ElfLinkage, ReadsExportsAndNeededLibrariesOfALibrary) {
  auto elf = read_elf_linkage(SEAMTRACK_FRAMEWORK_LIBRARY);
  ASSERT_TRUE(elf.ok()) << elf.error().what();
  const auto& exported = elf->exported;
  EXPECT_NE(std::find(exported.begin(), exported.end(),
                      "_ZN9seamtrack17pose_from_yaskawaERKNS_11YaskawaPoseE"),
            exported.end());
  EXPECT_NE(std::find(elf->needed.begin(), elf->needed.end(), "libc.so.6"), elf->needed.end());
  EXPECT_EQ(read_elf_linkage("/nonexistent.so").error().code, ErrorCode::not_found);
  const auto text = std::filesystem::temp_directory_path() / "seamtrack-not-elf.so";
  std::ofstream(text) << "not an ELF file\n";
  EXPECT_EQ(read_elf_linkage(text).error().code, ErrorCode::invalid_argument);
  std::filesystem::remove(text);
}

TEST(ElfLinkage, ReadsThePluginVersionNoteWithoutLoadingIt) {
  auto elf = read_elf_linkage(SEAMTRACK_SIMULATED_ROBOT_PLUGIN);
  ASSERT_TRUE(elf.ok()) << elf.error().what();
  ASSERT_TRUE(elf->note.has_value());
  EXPECT_EQ(elf->note->abi_version, SEAMTRACK_ABI_VERSION);
  EXPECT_EQ(elf->note->api_version, SEAMTRACK_API_VERSION);
  EXPECT_EQ(elf->note->sdk_version, SEAMTRACK_SDK_VERSION);
  EXPECT_EQ(elf->note->plugin_name, "simulated-robot");
  EXPECT_NE(std::find(elf->needed.begin(), elf->needed.end(), "libseamtrack.so.1"),
            elf->needed.end());
  EXPECT_FALSE(read_elf_linkage(SEAMTRACK_FRAMEWORK_LIBRARY)->note.has_value());
}

}  // namespace
}  // namespace seamtrack::host
