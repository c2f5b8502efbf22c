// Fuzz target: gyrocal-archive's configuration, archive::load_archive_config, on one
// archive.yaml's text written as a file (gyrocal-archive(8) "CONFIGURATION"; `gyrocal records`
// reads the same file with the same parser): the mapping, the password refusal, the journals'
// paths and station identities, poll_ms's bounds. InputError is its documented error channel
// and is caught; anything else is a finding. An accepted file must hold what the header
// promises: a database without a password, one journal at least, each path absolute and listed
// once, each station a plain identity.

#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "fuzz_support.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/archive/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const gyrocal::fuzz::ScratchDir scratch{"archive_config"};
    const auto file = scratch.write("archive.yaml", gyrocal::fuzz::as_text(data, size));
    try {
        const auto c = gyrocal::archive::load_archive_config(file);
        GYROCAL_FUZZ_CHECK(!c.database.empty());
        GYROCAL_FUZZ_CHECK(!gyrocal::archive::names_password(c.database));
        GYROCAL_FUZZ_CHECK(!c.journals.empty());
        GYROCAL_FUZZ_CHECK(c.poll_ms >= 50 && c.poll_ms <= 2000);
        std::set<std::string> paths;
        for (const auto& j : c.journals) {
            GYROCAL_FUZZ_CHECK(j.path.is_absolute());
            GYROCAL_FUZZ_CHECK(paths.insert(j.path.string()).second);
            GYROCAL_FUZZ_CHECK(!j.station.empty() && j.station.size() <= 64);
        }
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
    }
    return 0;
}
