#pragma once
// Reading a PDF back with the real poppler tools (pdfinfo, pdftotext, pdffonts; Debian
// package poppler-utils), for the tests of the certificate.

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

namespace gyrocal::test {

struct ToolRun {
    int status = -1;
    std::string output;  // stdout and stderr
};

inline ToolRun run_tool(const std::string& command) {
    ToolRun r;
    std::FILE* p = ::popen((command + " 2>&1").c_str(), "r");
    if (p == nullptr) {
        return r;
    }
    char buf[4096];
    std::size_t n = 0;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) {
        r.output.append(buf, n);
    }
    const int st = ::pclose(p);
    r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

inline std::string quoted(const std::filesystem::path& p) {
    return "'" + p.string() + "'";
}

// Every run of white space one space: a phrase is found wherever the page wraps it (lines
// break where the page is full, which moves with the length of paths and names).
inline std::string flat_text(const std::string& text) {
    std::string flat;
    for (const char c : text) {
        const bool space = c == ' ' || c == '\n' || c == '\t' || c == '\f' || c == '\r';
        if (!space) {
            flat += c;
        } else if (!flat.empty() && flat.back() != ' ') {
            flat += ' ';
        }
    }
    return flat;
}

// pdftotext -layout of pages first..last (0: to the end), flattened.
inline std::string pdf_text(const std::filesystem::path& pdf, int first = 1, int last = 0) {
    std::string range = " -f " + std::to_string(first);
    if (last > 0) {
        range += " -l " + std::to_string(last);
    }
    return flat_text(run_tool("pdftotext -layout" + range + " " + quoted(pdf) + " -").output);
}

}  // namespace gyrocal::test
