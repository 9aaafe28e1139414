// The TriggerLine contract against a real GPIO chip: SEAMTRACK_GPIO_CHIP (gpiochip0,
// /dev/gpiochip0, a number or a label), SEAMTRACK_GPIO_OUT and SEAMTRACK_GPIO_IN (offsets of two
// lines joined by a wire). Without a chip or without the variables it exits 77, which ctest reports
// as skipped.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "seamtrack/io/gpiod_trigger.hpp"
#include "trigger_contract.hpp"

namespace {

constexpr int kSkipped = 77;

std::optional<unsigned> offset_from(const char* variable) {
  const char* text = std::getenv(variable);
  if (!text || !*text) return std::nullopt;
  char* end = nullptr;
  const unsigned long value = std::strtoul(text, &end, 10);
  if (*end != '\0') return std::nullopt;
  return static_cast<unsigned>(value);
}

bool any_chip() {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev", ec))
    if (entry.path().filename().string().starts_with("gpiochip")) return true;
  return false;
}

seamtrack::io::GpiodTriggerOptions g_options;

}  // namespace

namespace seamtrack::io::contract {

INSTANTIATE_TEST_SUITE_P(Gpiod, TriggerLineContract,
                         ::testing::Values(TriggerBackend{
                             "Gpiod", []() -> Clock& { return system_clock(); },
                             []() -> Result<std::unique_ptr<TriggerLine>> {
                               auto line = GpiodTriggerLine::open(g_options);
                               if (!line.ok()) return std::move(line).error();
                               return std::unique_ptr<TriggerLine>(std::move(line).value());
                             }}),
                         backend_name);

}  // namespace seamtrack::io::contract

int main(int argc, char** argv) {
  if (!any_chip()) {
    std::printf(
        "SKIPPED: no /dev/gpiochipN on this machine (kernel without CONFIG_GPIOLIB?); "
        "the TriggerLine contract ran against the simulated line in gpio_tests\n");
    return kSkipped;
  }
  const char* chip = std::getenv("SEAMTRACK_GPIO_CHIP");
  const auto out = offset_from("SEAMTRACK_GPIO_OUT");
  const auto in = offset_from("SEAMTRACK_GPIO_IN");
  if (!chip || !*chip || !out || !in) {
    std::printf(
        "SKIPPED: set SEAMTRACK_GPIO_CHIP (e.g. gpiochip0), SEAMTRACK_GPIO_OUT and "
        "SEAMTRACK_GPIO_IN (line offsets, the output wired to the input) to run the "
        "TriggerLine contract on this machine's GPIO\n");
    return kSkipped;
  }
  g_options.chip = chip;
  g_options.output_offset = *out;
  g_options.input_offset = *in;
  std::printf("TriggerLine contract on %s, output %u wired to input %u\n", chip, *out, *in);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
