#include "gyrocal/preflight/history.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace gyrocal::preflight {

std::vector<EnvironmentSample> parse_history(const std::string& text) {
    std::vector<EnvironmentSample> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        EnvironmentSample s;
        char extra = 0;
        if (std::sscanf(line.c_str(), "%lf %lf %lf %c", &s.unix_s, &s.temperature_c,
                        &s.humidity_pct, &extra) == 3 &&
            std::isfinite(s.unix_s) && std::isfinite(s.temperature_c) &&
            std::isfinite(s.humidity_pct)) {
            // Oldest first: a sample older than the one before it (a clock stepped back) is
            // dropped rather than reordering what the soak rule reads.
            if (out.empty() || s.unix_s > out.back().unix_s) {
                out.push_back(s);
            }
        }
    }
    return out;
}

std::string format_sample(const EnvironmentSample& s) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.3f %.3f %.1f\n", s.unix_s, s.temperature_c, s.humidity_pct);
    return buf;
}

EnvironmentHistory::EnvironmentHistory(std::filesystem::path file, double keep_s, double interval_s)
    : file_(std::move(file)),
      keep_s_(keep_s),
      max_lines_(2 * static_cast<std::size_t>(std::ceil(keep_s / std::max(interval_s, 1.0))) + 2) {}

bool EnvironmentHistory::load(std::string& why) {
    samples_.clear();
    lines_in_file_ = 0;
    std::error_code ec;
    if (!std::filesystem::exists(file_, ec)) {
        return true;
    }
    std::ifstream in(file_, std::ios::binary);
    if (!in) {
        why = file_.string() + ": cannot be read";
        return false;
    }
    std::ostringstream text;
    text << in.rdbuf();
    samples_ = parse_history(text.str());
    lines_in_file_ = samples_.size();
    return true;
}

bool EnvironmentHistory::append(const EnvironmentSample& sample, std::string& why) {
    if (!samples_.empty() && sample.unix_s <= samples_.back().unix_s) {
        return true;  // not after the last: the rule reads the history in order
    }
    samples_.push_back(sample);
    // The memory holds the last keep_s only.
    const double oldest = sample.unix_s - keep_s_;
    std::size_t drop = 0;
    while (drop < samples_.size() && samples_[drop].unix_s < oldest) {
        ++drop;
    }
    samples_.erase(samples_.begin(), samples_.begin() + static_cast<std::ptrdiff_t>(drop));
    if (lines_in_file_ + 1 > max_lines_) {
        return rewrite(why);
    }
    std::error_code ec;
    std::filesystem::create_directories(file_.parent_path(), ec);
    std::ofstream out(file_, std::ios::binary | std::ios::app);
    out << format_sample(sample);
    out.flush();
    if (!out) {
        why = file_.string() + ": cannot be written";
        return false;
    }
    ++lines_in_file_;
    return true;
}

bool EnvironmentHistory::rewrite(std::string& why) {
    std::error_code ec;
    std::filesystem::create_directories(file_.parent_path(), ec);
    const std::filesystem::path tmp = file_.string() + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        for (const auto& s : samples_) {
            out << format_sample(s);
        }
        out.flush();
        if (!out) {
            why = tmp.string() + ": cannot be written";
            return false;
        }
    }
    std::filesystem::rename(tmp, file_, ec);
    if (ec) {
        why = file_.string() + ": " + ec.message();
        return false;
    }
    lines_in_file_ = samples_.size();
    return true;
}

std::vector<EnvironmentSample> EnvironmentHistory::recent(double now_unix_s) const {
    std::vector<EnvironmentSample> out;
    for (const auto& s : samples_) {
        if (s.unix_s >= now_unix_s - keep_s_ && s.unix_s <= now_unix_s) {
            out.push_back(s);
        }
    }
    return out;
}

}  // namespace gyrocal::preflight
