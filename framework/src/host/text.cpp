#include "seamtrack/host/text.hpp"

#include <algorithm>
#include <numeric>

namespace seamtrack::host {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

namespace {

std::size_t common_prefix(std::string_view a, std::string_view b) {
  std::size_t n = 0;
  while (n < a.size() && n < b.size() && a[n] == b[n]) ++n;
  return n;
}

// A typo (few edits), a shortened name ("rate" for "rate_hz") or a different ending on the same
// stem ("parameters" for "params").
bool plausible(std::string_view word, std::string_view candidate, std::size_t distance) {
  if (distance <= std::max<std::size_t>(1, word.size() / 3)) return true;
  const std::size_t shorter = std::min(word.size(), candidate.size());
  const std::size_t prefix = common_prefix(word, candidate);
  return shorter >= 3 && (prefix == shorter || (prefix >= 4 && 2 * prefix >= shorter));
}

}  // namespace

std::optional<std::string> closest_match(std::string_view word,
                                         const std::vector<std::string>& candidates) {
  std::optional<std::string> best;
  std::size_t best_distance = 0;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (!plausible(word, c, d) || (best && d >= best_distance)) continue;
    best_distance = d;
    best = c;
  }
  return best;
}

}  // namespace seamtrack::host
