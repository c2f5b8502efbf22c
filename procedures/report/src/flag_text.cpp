#include "gyrocal/report/flag_text.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <utility>

namespace gyrocal::report {

namespace {

struct Title {
    const char* code;
    const char* zh;
    const char* en;
};

// Every code the runner and the analysis raise (docs/metrology.md "The formulas"); an unknown one
// keeps its code.
constexpr Title kTitles[] = {
    {"read_delay", "读数延迟", "reading taken late"},
    {"rotation_time", "转动时间超限", "rotation took longer than its bound"},
    // No move took longer here: the table's acceleration rules 7.4's literal bound out.
    {"rotation_bound", "该速率下转台无法满足 7.4 的转动时间限",
     "7.4's rotation-time bound is beyond the table at this rate"},
    {"sample_retried", "采样丢失后重新触发", "sample lost and taken again"},
    {"frames_lost", "陀螺数据帧丢失", "gyro data frames lost"},
    {"gyro_warmup", "仪器处于预热状态", "instrument still warming up"},
    {"table_unlatched", "转台位置未锁存", "table position read, not latched"},
    {"table_not_in_position", "转台未到位", "table not reported in position"},
    {"environment", "环境条件", "laboratory conditions"},
    {"k_runs", "标度因数测量次数不足", "fewer scale-factor runs than 7.1 asks"},
    {"k_earth_rate", "地球自转角速度", "Earth rate"},
    {"earth_rate_uncompensated", "未补偿地球自转", "Earth rate not compensated"},
    {"bs_readings", "零位漂移读数", "zero-drift readings"},
    {"r_repeats", "重复测量次数不足", "fewer repeats than 7.5 asks"},
    {"station_flag", "测量站标记", "flagged by the station"},
    // The session suspended (a laboratory condition, a lost link) and redid the run.
    {"suspended", "测量中断，该组测量重做", "suspended; the run was redone"},
    // A redone run's warm-up was not repeated: the instrument kept power (issue 24 item 1).
    {"warm_up_kept", "重做时未重复预热（仪器保持通电）",
     "run redone without repeating its warm-up (the instrument kept power)"},
    // The reading window ran longer than planned (a slow link's round trips, retried samples).
    {"reading_window", "读数时间窗超出计划", "reading window longer than planned"},
    // A device link hung up during a reading or a move and was reopened (issue 24.4).
    {"link_reopened", "设备连接中断后已重新连接", "device link hung up and was reopened"},
};

// "/a/b/clause7/e.yaml:29:11: rest" → {"e.yaml", 29, "rest"}; nullopt when it does not start
// with a location.
struct Located {
    std::string file;
    long line = 0;
    std::string rest;
};

std::optional<Located> take_location(const std::string& s) {
    // The location ends at the first ": " after FILE:LINE[:COLUMN].
    const auto end = s.find(": ");
    if (end == std::string::npos) {
        return std::nullopt;
    }
    const std::string head = s.substr(0, end);
    if (head.find(' ') != std::string::npos) {
        return std::nullopt;
    }
    std::size_t colon = head.find(':');
    if (colon == std::string::npos || colon == 0) {
        return std::nullopt;
    }
    char* stop = nullptr;
    const long line = std::strtol(head.c_str() + colon + 1, &stop, 10);
    if (stop == head.c_str() + colon + 1 || line <= 0 || (*stop != '\0' && *stop != ':')) {
        return std::nullopt;
    }
    Located out;
    const std::string path = head.substr(0, colon);
    const auto slash = path.rfind('/');
    out.file = slash == std::string::npos ? path : path.substr(slash + 1);
    out.line = line;
    out.rest = s.substr(end + 2);
    return out;
}

// "reading 142: rest" → 142 and "rest".
std::optional<std::pair<long, std::string>> take_reading(const std::string& s) {
    static constexpr std::string_view kWord = "reading ";
    if (s.compare(0, kWord.size(), kWord) != 0) {
        return std::nullopt;
    }
    char* stop = nullptr;
    const long n = std::strtol(s.c_str() + kWord.size(), &stop, 10);
    if (stop == s.c_str() + kWord.size() || n <= 0 || *stop != ':') {
        return std::nullopt;
    }
    std::string rest = stop + 1;
    while (!rest.empty() && rest.front() == ' ') {
        rest.erase(0, 1);
    }
    return std::pair{n, rest};
}

// Any other absolute path left in the text is cut to its last part: a reader needs the file's
// name, not where the build put it.
std::string strip_paths(std::string s) {
    std::size_t pos = 0;
    while ((pos = s.find('/', pos)) != std::string::npos) {
        const bool starts = pos == 0 || s[pos - 1] == ' ' || s[pos - 1] == '(';
        if (!starts) {
            ++pos;
            continue;
        }
        std::size_t end = pos;
        while (end < s.size() && s[end] != ' ' && s[end] != ':' && s[end] != ')' && s[end] != ',') {
            ++end;
        }
        const auto last = s.rfind('/', end - 1);
        s.erase(pos, last + 1 - pos);
    }
    return s;
}

// "point 30° (line 144) was read …" → "point 30° was read …": raw.csv's line stays in
// results.json.
std::string without_csv_lines(std::string s) {
    static constexpr std::string_view kOpen = " (line ";
    std::size_t pos = 0;
    while ((pos = s.find(kOpen, pos)) != std::string::npos) {
        std::size_t end = pos + kOpen.size();
        while (end < s.size() && std::isdigit(static_cast<unsigned char>(s[end])) != 0) {
            ++end;
        }
        if (end < s.size() && s[end] == ')' && end > pos + kOpen.size()) {
            s.erase(pos, end + 1 - pos);
        } else {
            pos = end;
        }
    }
    return s;
}

const Title* find_title(const std::string& code) {
    for (const auto& t : kTitles) {
        if (code == t.code) {
            return &t;
        }
    }
    return nullptr;
}

}  // namespace

PlainFlag plain_flag(const analysis::Flag& flag) {
    PlainFlag out;
    out.code = flag.code;
    if (const Title* t = find_title(flag.code)) {
        out.title_zh = t->zh;
        out.title_en = t->en;
    } else {
        out.title_zh = flag.code;
        out.title_en = flag.code;
    }
    std::string rest = flag.message;
    if (auto loc = take_location(rest)) {
        const bool csv = loc->file.size() >= 4 && loc->file.substr(loc->file.size() - 4) == ".csv";
        if (!csv) {
            out.where = "procedure " + loc->file + ", line " + std::to_string(loc->line);
        }
        rest = loc->rest;
    }
    if (auto r = take_reading(rest)) {
        out.reading = r->first;
        rest = r->second;
    }
    out.detail = without_csv_lines(strip_paths(rest));
    return out;
}

std::string without_paths(std::string s) {
    return strip_paths(std::move(s));
}

const analysis::RawReading* flag_reading(const analysis::Flag& flag,
                                         const analysis::RawDataSet* raw) {
    static constexpr std::string_view kOpen = "(line ";
    const auto at = flag.message.find(kOpen);
    if (raw == nullptr || at == std::string::npos) {
        return nullptr;
    }
    const long line = std::strtol(flag.message.c_str() + at + kOpen.size(), nullptr, 10);
    for (const auto& r : raw->readings) {
        if (r.row.line == line) {
            return &r;
        }
    }
    return nullptr;
}

FlagKind flag_kind(const analysis::Flag& flag, const analysis::RawDataSet* raw,
                   double max_read_delay_s) {
    if (flag.code == "rotation_bound") {
        return FlagKind::method_note;
    }
    if (flag.code == "read_delay") {
        // Appendix A asks each point within 0.5 min of the start; at a rate whose full turn
        // takes longer, 7.6's own rates make the far points late whatever the station does.
        const analysis::RawReading* r = flag_reading(flag, raw);
        if (r != nullptr && r->rate_deg_s && *r->rate_deg_s > 0.0 &&
            360.0 / *r->rate_deg_s > max_read_delay_s) {
            return FlagKind::method_note;
        }
    }
    return FlagKind::deviation;
}

std::string flag_summary(const std::vector<analysis::Flag>& flags, bool chinese) {
    std::vector<std::pair<const analysis::Flag*, int>> counts;
    for (const auto& f : flags) {
        auto it = std::find_if(counts.begin(), counts.end(),
                               [&](const auto& c) { return c.first->code == f.code; });
        if (it == counts.end()) {
            counts.emplace_back(&f, 1);
        } else {
            ++it->second;
        }
    }
    std::string out;
    for (const auto& [f, n] : counts) {
        const PlainFlag p = plain_flag(*f);
        out += (out.empty() ? ""
                : chinese   ? "；"
                            : ", ") +
               (chinese ? p.title_zh : p.title_en) + " × " + std::to_string(n);
    }
    return out;
}

}  // namespace gyrocal::report
