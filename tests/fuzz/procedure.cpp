// Fuzz target: the procedure compiler (engine::compile_procedure) on one procedure file,
// against the default StationLimits. compile_procedure reads a path, so the input is written
// to a file in a scratch folder of this process, next to copies of procedures/clause7 so that
// the includes of a real procedure resolve. Every error is a diagnostic in the result, none is
// thrown, so nothing is caught.
// The engine's limits (engine/limits.hpp, the YAML reader's) bound what one input may cost.

#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "fuzz_support.hpp"
#include "gyrocal/engine/compiler.hpp"

namespace {

const gyrocal::fuzz::ScratchDir& scratch() {
    static const gyrocal::fuzz::ScratchDir dir{"procedure"};
    static const bool copied = [] {
        const std::filesystem::path clause7{GYROCAL_SOURCE_DIR "/procedures/clause7"};
        for (const auto& entry : std::filesystem::directory_iterator(clause7)) {
            std::filesystem::copy_file(entry.path(), dir.path() / entry.path().filename(),
                                       std::filesystem::copy_options::overwrite_existing);
        }
        return true;
    }();
    (void)copied;
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto file = scratch().write("fuzz-input.yaml", gyrocal::fuzz::as_text(data, size));
    const auto result = gyrocal::engine::compile_procedure(file, gyrocal::engine::StationLimits{});
    (void)result;
    return 0;
}
