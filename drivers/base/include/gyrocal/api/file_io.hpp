#pragma once
// Reading an input file and writing an output file, each one way for the whole station.
//
// read_text_file: a bounded, checked read of a file that comes from outside (a station, a
// procedure, a laboratory file, raw.csv). A missing file, anything but a regular file (a
// directory, a FIFO or /dev/zero: opened without blocking, then refused) or a file longer than
// the caller's limit is an InputError naming it; a file that is too long is refused at the
// line and column where it crosses the limit. Never an empty text in place of an error.
//
// write_file_atomically: an output (raw.csv, results.json, the certificate, the tokens, every
// export) written through ".NAME.tmp" beside it, created with O_EXCL | O_NOFOLLOW (a link
// planted at that name is never followed), flushed to the disk (fsync) and renamed over it, so that
// a reader, or the next start after a power cut, sees the old file or the whole new one, never
// half; on a failure the temporary is removed and the target untouched. With `mode` the temporary,
// and so the file, gets exactly those permissions (fchmod, whatever the umask or a stale
// temporary's mode), before a byte is written: the tokens file is 0600 (docs/console.md "Tokens").

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "gyrocal/api/result.hpp"

namespace gyrocal {

// `what` names the kind of file in the size message ("a YAML file", "raw.csv").
std::string read_text_file(const std::string& path, std::size_t limit, std::string_view what);

// The InputError for `text` (the first bytes read of `file`) being `size` bytes, beyond
// `limit`: at the line and column of the first byte past the limit.
[[noreturn]] void refuse_file_size(std::string_view text, const std::string& file,
                                   std::uintmax_t size, std::size_t limit, std::string_view what);

// Errc::io naming the file and the cause.
Result<void> write_file_atomically(const std::filesystem::path& path, std::string_view bytes,
                                   std::optional<std::filesystem::perms> mode = std::nullopt);

}  // namespace gyrocal
