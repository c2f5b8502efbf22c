// No driver writes to the standard streams (issue 10): a device logs through the logger its host
// lends it (drivers::HostContext::logger), under its name and behind the rate limit. This reads
// every source under drivers/ with comments and string literals blanked, and fails naming each
// line that writes to stdout or stderr, or to spdlog's default logger (which is not the host's).
// snprintf into a buffer is fine.

#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace gyrocal {
namespace {

// The text with comments and the insides of string and character literals (raw strings too)
// replaced by spaces, newlines kept, so that line numbers stay and prose cannot match.
std::string code_only(const std::string& text) {
    std::string out = text;
    const auto blank = [&](std::size_t from, std::size_t to) {
        for (std::size_t i = from; i < to && i < out.size(); ++i) {
            if (out[i] != '\n') {
                out[i] = ' ';
            }
        }
    };
    std::size_t i = 0;
    while (i < text.size()) {
        if (text.compare(i, 2, "//") == 0) {
            const std::size_t end = text.find('\n', i);
            blank(i, end == std::string::npos ? text.size() : end);
            i = end == std::string::npos ? text.size() : end;
        } else if (text.compare(i, 2, "/*") == 0) {
            const std::size_t end = text.find("*/", i + 2);
            const std::size_t stop = end == std::string::npos ? text.size() : end + 2;
            blank(i, stop);
            i = stop;
        } else if (text.compare(i, 2, "R\"") == 0 &&
                   (i == 0 || !(std::isalnum(static_cast<unsigned char>(text[i - 1])) != 0 ||
                                text[i - 1] == '_'))) {
            const std::size_t open = text.find('(', i + 2);
            if (open == std::string::npos) {
                break;
            }
            const std::string close = ")" + text.substr(i + 2, open - i - 2) + "\"";
            const std::size_t end = text.find(close, open);
            const std::size_t stop = end == std::string::npos ? text.size() : end + close.size();
            blank(i + 2, stop - 1);
            i = stop;
        } else if (text[i] == '"' || text[i] == '\'') {
            const char quote = text[i];
            std::size_t j = i + 1;
            while (j < text.size() && text[j] != quote && text[j] != '\n') {
                j += text[j] == '\\' ? 2U : 1U;
            }
            blank(i + 1, j);
            i = j + 1;
        } else {
            ++i;
        }
    }
    return out;
}

// What writes to a standard stream, or around the host's logger.
const std::vector<std::pair<std::regex, std::string>>& rules() {
    static const std::vector<std::pair<std::regex, std::string>> kRules = {
        {std::regex{R"(\bstd::w?(cout|cerr|clog)\b)"}, "a standard stream"},
        {std::regex{R"((^|[^\w.>])(::|std::)?(printf|vprintf|puts|putchar|perror)\s*\()"},
         "a write to stdout or stderr"},
        {std::regex{
             R"(\b(std::)?(fprintf|vfprintf|fputs|fputc|putc|fwrite)\s*\(.*\b(stderr|stdout)\b)"},
         "a write to stdout or stderr"},
        {std::regex{R"(\b(STDOUT_FILENO|STDERR_FILENO)\b)"}, "a write to fd 1 or 2"},
        {std::regex{R"(\b(fmt|std)::print(ln)?\s*\()"}, "a print to stdout"},
        {std::regex{R"(\bspdlog::(trace|debug|info|warn|error|critical|log|default_logger)\b)"},
         "spdlog's default logger, not the host's"},
    };
    return kRules;
}

// "file:line: what: the line" for each line of `text` a rule matches.
std::vector<std::string> findings(const std::string& text, const std::string& file) {
    std::vector<std::string> out;
    std::istringstream code{code_only(text)};
    std::istringstream original{text};
    std::string line;
    std::string shown;
    for (int n = 1; std::getline(code, line); ++n) {
        std::getline(original, shown);
        for (const auto& [rule, what] : rules()) {
            if (std::regex_search(line, rule)) {
                out.push_back(file + ":" + std::to_string(n) + ": " + what + ": " + shown);
                break;
            }
        }
    }
    return out;
}

TEST(StandardStreamsRule, FindsEachWayToWriteToTheStandardStreams) {
    for (const std::string bad : {
             "std::cerr << \"lost\\n\";",
             "    std::cout << x;",
             "std::clog << x;",
             "printf(\"%d\\n\", n);",
             "std::printf(\"x\");",
             "::puts(text);",
             "perror(\"open\");",
             "std::fprintf(stderr, \"x\");",
             "fprintf(stdout, \"%s\", s);",
             "std::fputs(s, stderr);",
             "fwrite(buf, 1, n, stderr);",
             "(void)::write(STDERR_FILENO, buf, n);",
             "fmt::print(\"{}\", x);",
             "spdlog::warn(\"link lost\");",
             "spdlog::default_logger()->info(\"x\");",
         }) {
        EXPECT_EQ(findings(bad, "f.cpp").size(), 1U) << bad;
    }
}

TEST(StandardStreamsRule, LeavesBuffersCommentsStringsAndLoggersAlone) {
    for (const std::string good : {
             "std::snprintf(buf, sizeof buf, \"%d\", n);",
             "snprintf(buf, sizeof buf, \"%d\", n);",
             "// never std::cerr nor printf(",
             "/* fprintf(stderr, x) */ int x;",
             "const char* help = \"use std::cout or printf( here\";",
             "auto s = R\"(std::cerr << printf(\")\";",
             "log_->warn(\"{}\", what);",
             "std::fprintf(file, \"%d\", n);",
             "my_printf(x); puts_count = 1;",
             "host->logger(\"gyro\")->error(\"x\");",
             "char c = '\"'; int printf_calls = 0;",
         }) {
        EXPECT_TRUE(findings(good, "f.cpp").empty()) << good;
    }
    // A block comment over several lines keeps the line numbers of what follows.
    const auto multi = findings("/* one\n std::cerr\n */\nstd::cerr << 1;\n", "f.cpp");
    ASSERT_EQ(multi.size(), 1U);
    EXPECT_EQ(multi[0].rfind("f.cpp:4: ", 0), 0U) << multi[0];
}

TEST(StandardStreamsRule, NoDriverWritesToTheStandardStreams) {
    const std::filesystem::path root = std::filesystem::path{GYROCAL_SOURCE_DIR} / "drivers";
    const std::set<std::string> sources = {".c", ".cc", ".cpp", ".cxx",
                                           ".h", ".hh", ".hpp", ".ipp"};
    std::vector<std::string> found;
    std::size_t files = 0;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
        if (!entry.is_regular_file() || sources.count(entry.path().extension().string()) == 0) {
            continue;
        }
        std::ifstream in(entry.path());
        ASSERT_TRUE(in) << entry.path();
        std::ostringstream text;
        text << in.rdbuf();
        ++files;
        for (auto& f :
             findings(text.str(), entry.path().lexically_relative(root.parent_path()).string())) {
            found.push_back(std::move(f));
        }
    }
    EXPECT_GT(files, 20U);  // the walk found the drivers (the count is only a floor)
    std::string all;
    for (const auto& f : found) {
        all += f + "\n";
    }
    EXPECT_TRUE(found.empty()) << "drivers log through the logger their host lends them "
                                  "(HostContext::logger), never to the standard streams:\n"
                               << all;
}

}  // namespace
}  // namespace gyrocal
