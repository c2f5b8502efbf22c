#pragma once
// Whether the certificate's fonts can draw a name (issue 30.5): a character neither of the PDF's
// two faces holds prints as an empty box on the certificate, so the door warns about it at
// `start` rather than the customer finding it on paper. A warning, not a refusal: the name is
// still the customer's, and the DCC carries it exactly.

#include <string>
#include <string_view>
#include <vector>

namespace gyrocal::report {

// The code points of `text` that neither the certificate's Latin face nor its CJK face
// (pdf_writer.hpp's kFont and kFontCjk, as fontconfig finds them here) covers, each once, in
// order of first appearance; spaces and other whitespace are never reported. Empty when both
// faces are missing from the machine too: then nothing can be said about coverage, and the
// certificate's own check (its fonts are a package dependency) speaks instead.
std::vector<char32_t> undrawable_characters(std::string_view text);

// "U+1F600" for each, joined by ", ".
std::string code_point_list(const std::vector<char32_t>& codes);

}  // namespace gyrocal::report
