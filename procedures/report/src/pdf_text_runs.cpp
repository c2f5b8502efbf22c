#include "pdf_text_runs.hpp"

namespace gyrocal::report::pdf {

std::pair<char32_t, std::size_t> decode(const std::string& s, std::size_t i) {
    const auto b = static_cast<unsigned char>(s[i]);
    const std::size_t n = b < 0x80           ? 1
                          : (b >> 5) == 0x6  ? 2
                          : (b >> 4) == 0xE  ? 3
                          : (b >> 3) == 0x1E ? 4
                                             : 1;
    if (n == 1 || i + n > s.size()) {
        return {b, 1};
    }
    char32_t c = b & (0x7F >> n);
    for (std::size_t k = 1; k < n; ++k) {
        c = (c << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
    }
    return {c, n};
}

bool is_cjk(char32_t c) {
    return (c >= 0x2E80 && c <= 0x9FFF) || (c >= 0xF900 && c <= 0xFAFF) ||
           (c >= 0xFE30 && c <= 0xFE4F) || (c >= 0xFF00 && c <= 0xFFEF);
}

std::vector<std::pair<std::string, bool>> face_runs(const std::string& s) {
    std::vector<std::pair<std::string, bool>> runs;
    for (std::size_t i = 0; i < s.size();) {
        const auto [c, n] = decode(s, i);
        const bool cjk = is_cjk(c);
        if (runs.empty() || runs.back().second != cjk) {
            runs.emplace_back(std::string{}, cjk);
        }
        runs.back().first.append(s, i, n);
        i += n;
    }
    return runs;
}

std::vector<std::string> wrap_lines(const std::string& s, double w,
                                    const std::function<double(const std::string&)>& width) {
    struct Piece {
        std::string text;
        bool space_before;
    };
    std::vector<Piece> pieces;
    std::size_t pos = 0;
    while (pos <= s.size()) {
        std::size_t end = s.find(' ', pos);
        if (end == std::string::npos) {
            end = s.size();
        }
        bool first = true;
        std::string part;
        const auto flush = [&] {
            if (!part.empty()) {
                pieces.push_back({part, first && pos != 0});
                first = false;
                part.clear();
            }
        };
        for (std::size_t i = pos; i < end;) {
            const auto [c, n] = decode(s, i);
            if (is_cjk(c)) {
                flush();
                part.assign(s, i, n);
                flush();
            } else {
                if (!part.empty() && width(part + s.substr(i, n)) > w) {
                    flush();
                }
                part.append(s, i, n);
            }
            i += n;
        }
        flush();
        pos = end + 1;
    }
    std::vector<std::string> lines;
    std::string line;
    for (const auto& p : pieces) {
        const std::string candidate =
            line.empty() ? p.text : line + (p.space_before ? " " : "") + p.text;
        if (!line.empty() && width(candidate) > w) {
            lines.push_back(line);
            line = p.text;
        } else {
            line = candidate;
        }
    }
    if (!line.empty() || lines.empty()) {
        lines.push_back(line);
    }
    return lines;
}

}  // namespace gyrocal::report::pdf
