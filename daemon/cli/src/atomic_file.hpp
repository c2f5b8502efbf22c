#pragma once
// Writing an output file so that a reader never sees half of it.

#include <filesystem>
#include <iosfwd>
#include <string_view>

namespace gyrocal::cli {

// Writes `bytes` to `path` through a temporary file beside it and a rename. On failure the
// message, naming the file, goes to `err` and the result is false; `path` is then untouched.
bool write_atomically(const std::filesystem::path& path, std::string_view bytes, std::ostream& err);

}  // namespace gyrocal::cli
