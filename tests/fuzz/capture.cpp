// Fuzz target: the capture parser (sim::parse_capture), the trust boundary of
// `gyrocal-sim --replay`. InputError is its documented error channel and is caught; anything
// else is a finding. A capture that parses must survive format_capture_header /
// format_capture_record and a second parse unchanged.

#include "gyrocal/sim/capture.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_support.hpp"
#include "gyrocal/api/diagnostic.hpp"

namespace {

bool same_header(const gyrocal::sim::CaptureHeader& a, const gyrocal::sim::CaptureHeader& b) {
    return a.device == b.device && a.protocol == b.protocol && a.link == b.link &&
           a.endpoint == b.endpoint && a.date == b.date && a.config == b.config &&
           a.config_sha256 == b.config_sha256 && a.gyrocal == b.gyrocal && a.clock == b.clock;
}

bool same_record(const gyrocal::sim::CaptureRecord& a, const gyrocal::sim::CaptureRecord& b) {
    return a.direction == b.direction && a.t_ns == b.t_ns && a.connection == b.connection &&
           a.bytes == b.bytes && a.by_device == b.by_device;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace gyrocal::sim;
    Capture parsed;
    try {
        parsed = parse_capture(gyrocal::fuzz::as_text(data, size), "fuzz.capture");
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
        GYROCAL_FUZZ_CHECK(error.diagnostics().size() <= kMaxCaptureDiagnostics);
        for (const auto& d : error.diagnostics()) {
            GYROCAL_FUZZ_CHECK(d.where.file == "fuzz.capture");
        }
        return 0;
    }
    for (const auto& r : parsed.records) {
        GYROCAL_FUZZ_CHECK(r.line >= 1 && r.connection >= 1);
        GYROCAL_FUZZ_CHECK(r.bytes.size() <= kMaxCaptureChunkBytes);
    }

    std::string written = format_capture_header(parsed.header);
    for (const auto& r : parsed.records) {
        written += format_capture_record(r);
    }
    Capture again;
    try {
        again = parse_capture(written, "written.capture");
    } catch (const gyrocal::InputError& error) {
        std::fprintf(stderr, "the written capture does not read back: %s\n", error.what());
        GYROCAL_FUZZ_CHECK(false);
    }
    GYROCAL_FUZZ_CHECK(same_header(parsed.header, again.header));
    GYROCAL_FUZZ_CHECK(again.records.size() == parsed.records.size());
    for (std::size_t i = 0; i < parsed.records.size(); ++i) {
        GYROCAL_FUZZ_CHECK(same_record(parsed.records[i], again.records[i]));
    }
    return 0;
}
