// The main() of a fuzz target outside a fuzz build: runs each file named on the command line,
// or each file of each folder named (in name order, so a failure reproduces), through
// LLVMFuzzerTestOneInput once. ctest runs it over the target's corpus (fuzz_replay.<target>);
// a developer runs it on one crash file under gdb or valgrind with the normal toolchain.
//
// A finding aborts (or, for an exception, terminates) the process, which fails the test. An
// empty or missing corpus fails too: a replay that runs nothing must not pass silently.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

std::vector<std::filesystem::path> inputs_of(const std::filesystem::path& arg) {
    if (!std::filesystem::is_directory(arg)) {
        return {arg};
    }
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(arg)) {
        if (entry.is_regular_file()) {
            files.push_back(entry.path());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s CORPUS_DIR_OR_FILE...\n", argv[0]);
        return 2;
    }
    std::size_t runs = 0;
    for (int i = 1; i < argc; ++i) {
        for (const auto& file : inputs_of(argv[i])) {
            std::ifstream in(file, std::ios::binary);
            if (!in) {
                std::fprintf(stderr, "cannot read %s\n", file.c_str());
                return 1;
            }
            const std::vector<char> bytes{std::istreambuf_iterator<char>(in),
                                          std::istreambuf_iterator<char>()};
            // The name first, so the log says which input a finding came from.
            std::fprintf(stderr, "replay %s (%zu bytes)\n", file.c_str(), bytes.size());
            // A zero-size input still gets a valid pointer, as libFuzzer gives one.
            static const std::uint8_t kEmpty = 0;
            const auto* data =
                bytes.empty() ? &kEmpty : reinterpret_cast<const std::uint8_t*>(bytes.data());
            LLVMFuzzerTestOneInput(data, bytes.size());
            ++runs;
        }
    }
    if (runs == 0) {
        std::fprintf(stderr, "no inputs found in the corpus\n");
        return 1;
    }
    std::fprintf(stderr, "%zu input(s) replayed\n", runs);
    return 0;
}
