#include "atomic_file.hpp"

#include <ostream>

#include "gyrocal/api/file_io.hpp"

namespace gyrocal::cli {

bool write_atomically(const std::filesystem::path& path, std::string_view bytes,
                      std::ostream& err) {
    if (auto written = write_file_atomically(path, bytes); !written) {
        err << "error: " << written.error().message << "\n";
        return false;
    }
    return true;
}

}  // namespace gyrocal::cli
