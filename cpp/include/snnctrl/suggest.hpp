// "Did you mean": the nearest known name to a mistyped one, for the messages of the core
// (unknown scenario keys, choices, methods) and, bound to Python, of the Python face
// (overrides, presets). Case-insensitive edit distance (insertions, deletions,
// substitutions and swaps of neighbours).
#pragma once
#include <string>
#include <vector>

namespace snnctrl {

// Case-insensitive optimal-string-alignment distance between a and b.
std::size_t edit_distance(const std::string& a, const std::string& b);

// The known name nearest to `word` (the first of equals), or "" when none is close: a
// name equal but for case always is; otherwise at most max(1, (size + 1) / 3) edits and
// fewer than the word's length (no 'A' for 'N').
std::string suggest(const std::string& word, const std::vector<std::string>& known);

// "did you mean 'x'? " (with the trailing space), or "" when suggest() finds nothing.
std::string did_you_mean(const std::string& word, const std::vector<std::string>& known);

// The names joined by ", ", cut after `max` with ", ... (n more)".
std::string short_list(const std::vector<std::string>& names, std::size_t max = 12);

}  // namespace snnctrl
