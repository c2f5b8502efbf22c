#pragma once
// The format engine of a protocol file (docs/connecting.md, gyrocal-protocol(5)): command
// templates with printf-like argument formats, reply patterns with typed fields, and the line
// checksums. Pure functions on text, unit-tested and fuzzed without any I/O (STYLE: framing
// separate from decoding, gpsd's get_packet / parse_packet).
//
// A command template is literal text with placeholders `{name:FORMAT[:UNIT]}`: FORMAT one
// printf conversion (%d, %u, %x, %X, %f, %.6f, %e, %g, %s with flags and width), UNIT how the
// device counts the value gyrocal gives in degrees (deg, mdeg, udeg, arcsec, rad, or a number of
// device units per degree). A reply pattern is literal text with fields `{name:TYPE[:UNIT]}`:
// TYPE [width]f (a decimal number), [width]d (a signed integer), [width]x (hex), [width]s (a
// word, or exactly width characters), rest (the rest of the line); a space in a pattern matches
// one or more spaces. `{{` and `}}` are literal braces.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "gyrocal/api/result.hpp"

namespace gyrocal::drivers::stream {

// Limits of one template or pattern (gyrocal-protocol(5) "LIMITS").
inline constexpr std::size_t kMaxTemplateBytes = 256;
inline constexpr std::size_t kMaxPlaceholders = 16;
inline constexpr std::size_t kMaxLineBytes = 1024;

// Device units per gyrocal unit (degree, degree per second), from a UNIT word or number.
std::optional<double> parse_unit(std::string_view unit);

struct Placeholder {
    std::string name;
    std::string format;  // the printf conversion, "%.6f"
    char conversion = 'f';
    double scale = 1.0;
};

struct Literal {
    std::string text;
};

using TemplatePart = std::variant<Literal, Placeholder>;

// One command template, compiled once.
struct CommandTemplate {
    std::vector<TemplatePart> parts;
    std::string source;
};

// Compiles `text`; the error says what is wrong and at which character (0-based).
Result<CommandTemplate> compile_command(std::string_view text);

// An argument's value: a number (scaled) or a word (a pointing).
using Value = std::variant<double, std::int64_t, std::string>;
using Values = std::map<std::string, Value, std::less<>>;

// Formats the template with `args`; Errc::invalid_argument names a missing argument or one
// whose type does not fit its conversion.
Result<std::string> format_command(const CommandTemplate& t, const Values& args);

enum class FieldType { real, integer, hex, word, rest, byte };

struct Field {
    std::string name;  // "_" ignores the field
    FieldType type = FieldType::real;
    std::size_t width = 0;  // 0: as long as the type allows
    double scale = 1.0;
};

using PatternPart = std::variant<Literal, Field>;

struct ReplyPattern {
    std::vector<PatternPart> parts;
    std::string source;
};

Result<ReplyPattern> compile_reply(std::string_view text);

// Matches a whole reply payload (terminator and checksum already stripped); nullopt when the
// line is not this reply. Real fields are divided by their scale; integer and hex fields too
// when the scale is not 1 (then they are reals).
std::optional<Values> match_reply(const ReplyPattern& p, std::string_view line);

// Checksums of a line (gyrocal-protocol(5) "CHECKSUMS"). crc16 is CRC-16/MODBUS
// (polynomial 0x8005 reflected as 0xA001, initial 0xFFFF, no final XOR), the variant most
// ASCII controllers that carry one use.
enum class ChecksumType { none, sum, xor8, crc16 };
std::optional<ChecksumType> parse_checksum_type(std::string_view word);
std::uint32_t checksum_of(ChecksumType type, std::string_view payload);

struct Checksum {
    ChecksumType type = ChecksumType::none;
    std::string format;  // how it is written after the payload: "*%02X"
};

// payload + the formatted checksum (nothing for none).
std::string append_checksum(const Checksum& c, std::string_view payload);

enum class ChecksumCheck { ok, bad, unshaped };
// Splits `line` into payload and checksum and checks it; `payload` is set for ok. `bad`: the
// line is shaped like a checksummed line whose sum does not match (a damaged reply);
// `unshaped`: it is not (noise). Hex digits are accepted in either case.
ChecksumCheck check_checksum(const Checksum& c, std::string_view line, std::string& payload);

// C escapes in `text` shown for a terminal: "\r", "\n", "\xNN" for other non-printables.
std::string visible(std::string_view bytes);

}  // namespace gyrocal::drivers::stream
