// Spelling suggestions for names a user got wrong: the known word nearest to a typo by edit
// distance, for the .ray reader's commands and the command line's options alike.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace raygrid {

// Levenshtein distance: insertions, deletions and substitutions of single bytes.
std::size_t editDistance(std::string_view a, std::string_view b);

// The candidate nearest to word when it is near enough to be a slip of the keyboard (at most
// two edits, or a third of the word's length for long words); empty when none is.
std::string nearestWord(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace raygrid
