#include "atomic_file.hpp"

#include <fstream>
#include <ostream>
#include <string>
#include <system_error>

namespace gyrocal::cli {

bool write_atomically(const std::filesystem::path& path, std::string_view bytes,
                      std::ostream& err) {
    // Same directory as the target, so the rename cannot cross file systems.
    auto tmp = path;
    tmp.replace_filename("." + path.filename().string() + ".tmp");
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.flush();
        if (!out) {
            err << "error: " << tmp.string() << ": cannot write\n";
            std::error_code ignored;
            std::filesystem::remove(tmp, ignored);
            return false;
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        err << "error: " << path.string() << ": " << ec.message() << "\n";
        std::error_code ignored;
        std::filesystem::remove(tmp, ignored);
        return false;
    }
    return true;
}

}  // namespace gyrocal::cli
