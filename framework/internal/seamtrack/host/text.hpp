// Small text helpers for messages: did-you-mean suggestions.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace seamtrack::host {

// Levenshtein distance.
std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidate closest to `word` (fewest edits) among the plausible ones: a typo (at most
// max(1, |word| / 3) edits), a shortened name ("rate" for "rate_hz") or the same stem with another
// ending ("parameters" for "params"); nullopt when none is plausible.
std::optional<std::string> closest_match(std::string_view word,
                                         const std::vector<std::string>& candidates);

}  // namespace seamtrack::host
