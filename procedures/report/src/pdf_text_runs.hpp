#pragma once
// Text for the certificate's cairo pages, before any drawing: UTF-8 taken apart into runs of
// one face (cairo's text API takes one face at a time, so DejaVu Sans draws the Latin, ″ ° ᵢ
// and Greek, Noto Sans CJK SC the Chinese), and a paragraph broken into lines that fit a width.
// Pure functions; the width of a piece of text is measured by the caller.

#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace gyrocal::report::pdf {

// The code point at s[i] and its length in bytes (a malformed byte counts as one).
std::pair<char32_t, std::size_t> decode(const std::string& s, std::size_t i);

// CJK radicals to ideographs, CJK punctuation, compatibility ideographs, full-width forms.
bool is_cjk(char32_t c);

// The text in runs of one face: {run, is CJK}.
std::vector<std::pair<std::string, bool>> face_runs(const std::string& s);

// Splits text into lines no wider than `w` as `width` measures them: at spaces, between
// Chinese characters (which take no spaces), and inside a word wider than a line (a hash, a
// path), so no line runs past the margin whatever the text.
std::vector<std::string> wrap_lines(const std::string& s, double w,
                                    const std::function<double(const std::string&)>& width);

}  // namespace gyrocal::report::pdf
