// Small text helpers for messages: did-you-mean suggestions.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace seamtrack::host {

// Levenshtein distance.
std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidate closest to `word` when it is close enough to be a plausible typo
// (distance <= max(1, |word| / 3)), else nullopt.
std::optional<std::string> closest_match(std::string_view word,
                                         const std::vector<std::string>& candidates);

}  // namespace seamtrack::host
