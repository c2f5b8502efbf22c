#pragma once
// Helpers shared by the fuzz targets: a check that turns a broken invariant into a crash (so
// libFuzzer, and the corpus replay, report it like any other finding), deterministic chunk
// splits of one input, and a per-process scratch folder for the APIs that read files.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>

// Aborts with the condition and where it failed: a fuzz finding, not a handled error.
#define GYROCAL_FUZZ_CHECK(cond)                                                               \
    do {                                                                                       \
        if (!(cond)) {                                                                         \
            std::fprintf(stderr, "%s:%d: fuzz check failed: %s\n", __FILE__, __LINE__, #cond); \
            std::abort();                                                                      \
        }                                                                                      \
    } while (false)

namespace gyrocal::fuzz {

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

// Chunk sizes for feeding one input to a stream decoder in pieces. They are derived from the
// input itself (FNV-1a, then splitmix64), so a crash input reproduces with the same splits
// under libFuzzer and in the replay, and no input bytes are spent on choosing them.
class Splitter {
  public:
    explicit Splitter(std::string_view input) {
        state_ = 0xcbf29ce484222325ULL;
        for (const char c : input) {
            state_ = (state_ ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
        }
    }

    // The next chunk's size, in [1, remaining]; mostly short, as a socket or a serial port
    // delivers bytes, with single bytes and whole rests mixed in.
    std::size_t next(std::size_t remaining) {
        const std::uint64_t r = draw();
        std::size_t size = 0;
        switch (r % 4) {
            case 0:
                size = 1;
                break;
            case 1:
                size = 1 + static_cast<std::size_t>((r >> 8) % 8);
                break;
            case 2:
                size = 1 + static_cast<std::size_t>((r >> 8) % 64);
                break;
            default:
                size = remaining;
                break;
        }
        return size < remaining ? size : remaining;
    }

  private:
    std::uint64_t draw() {
        std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    }

    std::uint64_t state_;
};

// A folder of this process's own (in /dev/shm when there is one: every execution writes a
// file, and memory is faster than a disk), removed when the process exits normally. A crash
// leaves it behind; its name says which target and process it belonged to.
class ScratchDir {
  public:
    explicit ScratchDir(std::string_view target) {
        std::error_code ec;
        const std::filesystem::path shm{"/dev/shm"};
        const auto base =
            std::filesystem::is_directory(shm, ec) ? shm : std::filesystem::temp_directory_path();
        path_ = base / ("gyrocal-fuzz-" + std::string{target} + "-" + std::to_string(::getpid()));
        std::filesystem::create_directories(path_);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }

    const std::filesystem::path& path() const { return path_; }

    // Replaces `name` in the folder with `content` and returns its path.
    std::filesystem::path write(const std::string& name, std::string_view content) const {
        const auto file = path_ / name;
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(content.data(), static_cast<std::streamsize>(content.size()));
        out.close();
        GYROCAL_FUZZ_CHECK(out.good());
        return file;
    }

  private:
    std::filesystem::path path_;
};

}  // namespace gyrocal::fuzz
