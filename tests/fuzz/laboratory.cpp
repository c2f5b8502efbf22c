// Fuzz target: the laboratory model, station::parse_laboratory, on one laboratory file's text
// (docs/certificate.md "Laboratory file"): the schema, the bounded texts, the signatories, the
// certificate number's format; then, for a file it accepts, the numbers that format makes (every
// one must hold its serial) and the signatory look-up. InputError is its documented error channel
// and is caught; anything else is a finding.

#include "gyrocal/station/laboratory.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "gyrocal/api/diagnostic.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const auto lab = gyrocal::station::parse_laboratory(
            std::string{gyrocal::fuzz::as_text(data, size)}, "laboratory.yaml");
        GYROCAL_FUZZ_CHECK(!lab.identity.name.empty());  // required
        GYROCAL_FUZZ_CHECK(lab.signatories.size() <= gyrocal::station::kSignatoriesMax);
        const std::string n1 = lab.certificate_number(1, 2026);
        const std::string n2 = lab.certificate_number(123456789, 2026);
        GYROCAL_FUZZ_CHECK(n1 != n2);  // {serial} is required: two serials, two numbers
        GYROCAL_FUZZ_CHECK(n2.find("123456789") != std::string::npos);
        for (const auto& s : lab.signatories) {
            GYROCAL_FUZZ_CHECK(lab.signatory(s.name).has_value());
        }
    } catch (const gyrocal::InputError& error) {
        GYROCAL_FUZZ_CHECK(!error.diagnostics().empty());
    }
    return 0;
}
