#include "gyrocal/api/file_io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "gyrocal/api/diagnostic.hpp"

namespace gyrocal {

namespace {

// "1048576 bytes (1 MiB)"
std::string bytes_text(std::size_t n) {
    std::string s = std::to_string(n) + " bytes";
    if (n % (std::size_t{1} << 20) == 0) {
        s += " (" + std::to_string(n >> 20) + " MiB)";
    }
    return s;
}

struct Fd {
    int fd = -1;
    ~Fd() {
        if (fd >= 0) {
            ::close(fd);
        }
    }
};

}  // namespace

void refuse_file_size(std::string_view text, const std::string& file, std::uintmax_t size,
                      std::size_t limit, std::string_view what) {
    const std::string_view head = text.substr(0, limit);
    const auto newlines = std::count(head.begin(), head.end(), '\n');
    const std::size_t last = head.rfind('\n');
    const std::size_t column =
        last == std::string_view::npos ? head.size() : head.size() - last - 1;
    throw InputError(
        Diagnostic{{file, static_cast<int>(newlines) + 1, static_cast<int>(column) + 1},
                   "",
                   "the file is " + std::to_string(size) + " bytes, more than the limit of " +
                       bytes_text(limit) + " for " + std::string{what}});
}

std::string read_text_file(const std::string& path, std::size_t limit, std::string_view what) {
    const auto fail = [&path](const std::string& message) {
        throw InputError(Diagnostic{{path, 0, 0}, "", message});
    };
    // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer.
    Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
    if (f.fd < 0) {
        fail(std::string{"cannot open: "} + std::strerror(errno));
    }
    struct stat st {};
    if (::fstat(f.fd, &st) != 0) {
        fail(std::string{"cannot read: "} + std::strerror(errno));
    }
    if (!S_ISREG(st.st_mode)) {
        const char* kind = S_ISDIR(st.st_mode)    ? "a directory"
                           : S_ISFIFO(st.st_mode) ? "a FIFO"
                           : S_ISCHR(st.st_mode)  ? "a character device"
                           : S_ISBLK(st.st_mode)  ? "a block device"
                           : S_ISSOCK(st.st_mode) ? "a socket"
                                                  : "a special file";
        fail(std::string{"not a regular file ("} + kind + ")");
    }
    // One byte beyond the limit tells a file that is too long, whatever st_size said.
    std::string text(std::min<std::uintmax_t>(static_cast<std::uintmax_t>(st.st_size), limit) + 1,
                     '\0');
    std::size_t got = 0;
    while (got <= limit) {
        if (got == text.size()) {
            text.resize(std::min(text.size() * 2, limit + 1));
        }
        const ssize_t n = ::read(f.fd, text.data() + got, text.size() - got);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n < 0) {
            fail(std::string{"cannot read: "} + std::strerror(errno));
        }
        if (n == 0) {
            break;
        }
        got += static_cast<std::size_t>(n);
    }
    text.resize(got);
    if (got > limit) {
        refuse_file_size(text, path,
                         std::max<std::uintmax_t>(static_cast<std::uintmax_t>(st.st_size), got),
                         limit, what);
    }
    return text;
}

Result<void> write_file_atomically(const std::filesystem::path& path, std::string_view bytes,
                                   std::optional<std::filesystem::perms> mode) {
    // Same directory as the target, so the rename cannot cross file systems.
    std::filesystem::path tmp = path;
    tmp.replace_filename("." + path.filename().string() + ".tmp");
    const auto fail = [&](const std::string& why) -> Result<void> {
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        return make_error(Errc::io, "cannot write " + path.string() + ": " + why);
    };
    {
        const auto bits = mode ? static_cast<mode_t>(*mode) : mode_t{0644};
        // Created here and now, never opened: a planted symlink or file at the temporary's name
        // (issue 30 item 7) is removed (unlink takes the link, not its target) and, if it comes
        // back before the open, makes O_EXCL fail instead of being written through.
        Fd f{-1};
        for (int attempt = 0; attempt < 3 && f.fd < 0; ++attempt) {
            if (::unlink(tmp.c_str()) != 0 && errno != ENOENT) {
                return make_error(Errc::io, "cannot write " + path.string() + ": " +
                                                tmp.filename().string() + ": " +
                                                std::strerror(errno));
            }
            f.fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, bits);
            if (f.fd < 0 && errno != EEXIST) {
                break;
            }
        }
        if (f.fd < 0) {
            return make_error(Errc::io,
                              "cannot write " + path.string() + ": " + std::strerror(errno));
        }
        // O_CREAT's mode goes through the umask and leaves a stale temporary's as it was.
        if (mode && ::fchmod(f.fd, bits) != 0) {
            return fail(std::strerror(errno));
        }
        std::size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n = ::write(f.fd, bytes.data() + done, bytes.size() - done);
            if (n < 0 && errno == EINTR) {
                continue;
            }
            if (n < 0) {
                return fail(std::strerror(errno));
            }
            done += static_cast<std::size_t>(n);
        }
        if (::fsync(f.fd) != 0) {
            return fail(std::strerror(errno));
        }
        const int fd = f.fd;
        f.fd = -1;
        if (::close(fd) != 0) {
            return fail(std::strerror(errno));
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        return fail(ec.message());
    }
    return {};
}

}  // namespace gyrocal
