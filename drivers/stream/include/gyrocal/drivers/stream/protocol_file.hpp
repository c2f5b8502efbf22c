#pragma once
// A protocol file (gyrocal-protocol(5)): how one ASCII turntable controller is spoken to, parsed
// once into one value that every consumer takes (STYLE: "the description is parsed once"). Its
// model is EPICS StreamDevice: commands, replies, formats, terminators and checksums in a file,
// one driver for every ASCII device.
//
// Every problem is reported at file:line:column naming its key, and the file is read within
// the limits of yaml_reader.hpp and the ones below (gyrocal-protocol(5) "LIMITS").

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/api/result.hpp"
#include "gyrocal/drivers/stream/template.hpp"

namespace gyrocal::drivers::stream {

inline constexpr std::size_t kMaxSteps = 8;                 // steps of one operation
inline constexpr std::size_t kMaxInitSteps = 16;            // steps of the init sequence
inline constexpr std::size_t kMaxTableEntries = 256;        // errors, states, bits of one file
inline constexpr int kMaxTimeoutMs = 600'000;               // a reference move may take minutes
inline constexpr std::size_t kMaxChecksumFormatBytes = 32;  // "*%02X", "<%04X>": short

// Status flags a state value or a bit sets.
enum class Flag { ready, moving, in_position, fault, estop, remote, pointing_busy };
std::optional<Flag> parse_flag(std::string_view word);

// One request and its reply.
struct Step {
    CommandTemplate send;
    std::optional<ReplyPattern> reply;  // none: the controller answers nothing
    int timeout_ms = 0;                 // 0: the file's
    // false: the request must not be sent again after a lost reply (a relative move, a
    // trigger): the driver reads state back instead.
    bool repeatable = true;
    // After the request (answered or not), ask the error query and fail on a code.
    bool check_error = false;
    int delay_ms = 0;  // wait after the step (station clock), e.g. a controller's settling
    // After the step, poll the status operation (poll_interval_ms, station clock) until this
    // flag is set, within the step's timeout: a reference move the controller answers at once.
    std::optional<Flag> until;
    bool until_at_rest = false;  // `until: at_rest`: polled until the table is not moving
    // The out-terminator of this step alone: PI's single-byte commands (#5, #24) take none.
    std::optional<std::string> out_terminator;
    SourceLocation where;
};

struct Operation {
    std::vector<Step> steps;
};

struct ErrorCode {
    Errc errc = Errc::protocol;
    std::string text;  // the controller's own words, from its manual
};

// The operation names a file may define (gyrocal-protocol(5) "OPERATIONS").
const std::vector<std::string>& operation_names();

struct ProtocolFile {
    std::string file;
    std::string name;
    std::string out_terminator = "\r\n";
    std::string in_terminator = "\n";
    Checksum checksum;
    int timeout_ms = 500;
    int retries = 2;
    // An error answer any request may get instead of its reply ("ERR {error:d} {text:rest}").
    std::optional<ReplyPattern> error_reply;
    // A query that returns the controller's last error code (PI's ERR?, Newport's TE).
    std::optional<Step> error_query;
    // The code error_query answers when there is none.
    Value no_error = std::int64_t{0};
    std::map<std::string, ErrorCode, std::less<>> errors;  // code as written → error
    Errc default_errc = Errc::protocol;
    // A `status` field's bits, by flag.
    std::map<Flag, std::uint64_t> status_bits;
    // A `faults` field's bits (a positioner error word) and what each means.
    std::map<std::uint64_t, std::string> fault_bits;
    // A `state` field's values, the flags each sets and its name in the manual.
    struct State {
        std::vector<Flag> flags;
        std::string text;
    };
    std::map<std::string, State, std::less<>> states;
    std::vector<Step> init;
    std::map<std::string, Operation, std::less<>> operations;

    const Operation* find(std::string_view op) const {
        const auto it = operations.find(op);
        return it == operations.end() ? nullptr : &it->second;
    }
};

// A Value as the text a table is keyed by ("28", "-1024", "A").
std::string value_key(const Value& v);

// Parses a protocol file's text; every diagnostic goes to `sink` and nothing is returned when
// there is any.
std::optional<ProtocolFile> parse_protocol(std::string_view text, const std::string& file,
                                           DiagnosticSink& sink);
// Reads and parses a file (yaml_reader.hpp's bounded read); InputError on any problem.
ProtocolFile load_protocol(const std::string& path);

}  // namespace gyrocal::drivers::stream
