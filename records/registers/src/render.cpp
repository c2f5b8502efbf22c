// The registers' text tables and JSON (render.hpp).
#include "gyrocal/records/render.hpp"

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

namespace gyrocal::records {

namespace {

using Json = nlohmann::ordered_json;

Json json_of(const std::optional<double>& v) {
    return v ? Json(*v) : Json(nullptr);
}
Json json_of(const Figure& f) {
    return Json{{"value", json_of(f.value)}, {"U", json_of(f.expanded)}};
}

// Columns padded to their widest cell, two spaces apart.
std::string aligned(const std::vector<std::vector<std::string>>& cells) {
    if (cells.size() <= 1) {
        return "(none)\n";
    }
    std::vector<std::size_t> width(cells.front().size(), 0);
    for (const auto& row : cells) {
        for (std::size_t i = 0; i < row.size(); ++i) {
            width[i] = std::max(width[i], row[i].size());
        }
    }
    std::ostringstream out;
    for (const auto& row : cells) {
        std::string line;
        for (std::size_t i = 0; i < row.size(); ++i) {
            line += row[i];
            if (i + 1 < row.size()) {
                line += std::string(width[i] - row[i].size() + 2, ' ');
            }
        }
        out << line << "\n";
    }
    return out.str();
}

std::string text_of(const std::optional<double>& v) {
    if (!v) {
        return "-";
    }
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", *v);
    return buffer;
}
std::string text_of(const Figure& f) {
    return f.value ? text_of(f.value) + " ± " + text_of(f.expanded) : std::string{"-"};
}
std::string or_dash(const std::string& s) {
    return s.empty() ? std::string{"-"} : s;
}

}  // namespace

std::string json_of(const std::vector<CertificateRow>& rows) {
    Json list = Json::array();
    for (const auto& c : rows) {
        list.push_back(
            {{"station", c.station},
             {"session", c.session},
             {"number", c.number},
             {"version", c.version},
             {"state", c.state},
             {"replaces", c.replaces},
             {"replaced_by", c.replaced_by},
             {"correction", c.correction},
             {"issued_at", c.issued_at},
             {"signatory", c.signatory},
             {"instrument", {{"model", c.instrument_model}, {"serial", c.instrument_serial}}},
             {"customer", c.customer}});
    }
    return Json{{"certificates", list}}.dump() + "\n";
}

std::string json_of(const std::string& serial, const std::vector<Calibration>& rows) {
    Json list = Json::array();
    for (const auto& c : rows) {
        list.push_back({{"station", c.station},
                        {"session", c.session},
                        {"date", c.date},
                        {"number", c.number},
                        {"K", json_of(c.k)},
                        {"E", json_of(c.e)},
                        {"R", json_of(c.r)}});
    }
    return Json{{"serial", serial}, {"calibrations", list}}.dump() + "\n";
}

std::string json_of(const std::vector<Standard>& rows) {
    Json list = Json::array();
    for (const auto& s : rows) {
        list.push_back({{"station", s.station},
                        {"role", s.role},
                        {"serial", s.serial},
                        {"manufacturer", s.manufacturer},
                        {"model", s.model},
                        {"certificate", s.certificate},
                        {"calibrated_by", s.calibrated_by},
                        {"due", s.due}});
    }
    return Json{{"standards", list}}.dump() + "\n";
}

std::string json_of(const std::string& serial, const std::vector<Use>& rows) {
    Json list = Json::array();
    for (const auto& u : rows) {
        list.push_back({{"station", u.station},
                        {"session", u.session},
                        {"role", u.role},
                        {"number", u.number},
                        {"issued_at", u.issued_at},
                        {"instrument_serial", u.instrument_serial},
                        {"customer", u.customer}});
    }
    return Json{{"standard", serial}, {"used_by", list}}.dump() + "\n";
}

std::string json_of(const std::vector<Refusal>& rows) {
    Json list = Json::array();
    for (const auto& f : rows) {
        list.push_back({{"station", f.station},
                        {"journal", f.journal},
                        {"session", f.session},
                        {"journal_path", f.journal_path},
                        {"stated_station", f.stated_station},
                        {"reason", f.reason},
                        {"first_refused_at", f.first_at},
                        {"last_refused_at", f.last_at}});
    }
    return Json{{"refused", list}}.dump() + "\n";
}

std::string table_of(const std::vector<CertificateRow>& rows) {
    std::vector<std::vector<std::string>> cells{{"number", "version", "state", "replaces",
                                                 "replaced by", "issued", "station", "serial",
                                                 "customer"}};
    for (const auto& c : rows) {
        cells.push_back({c.number, std::to_string(c.version), c.state, or_dash(c.replaces),
                         or_dash(c.replaced_by), c.issued_at, c.station, c.instrument_serial,
                         or_dash(c.customer)});
    }
    return aligned(cells);
}

std::string table_of(const std::vector<Calibration>& rows) {
    std::vector<std::vector<std::string>> cells{
        {"date", "station", "session", "certificate", "K (counts/°)", "E (″)", "R (″)"}};
    for (const auto& c : rows) {
        cells.push_back({c.date, c.station, c.session, or_dash(c.number), text_of(c.k),
                         text_of(c.e), text_of(c.r)});
    }
    return aligned(cells);
}

std::string table_of(const std::vector<Standard>& rows) {
    std::vector<std::vector<std::string>> cells{
        {"due", "station", "role", "serial", "model", "certificate", "calibrated by"}};
    for (const auto& s : rows) {
        cells.push_back({or_dash(s.due), s.station, s.role, s.serial, or_dash(s.model),
                         or_dash(s.certificate), or_dash(s.calibrated_by)});
    }
    return aligned(cells);
}

std::string table_of(const std::vector<Use>& rows) {
    std::vector<std::vector<std::string>> cells{
        {"certificate", "issued", "station", "session", "role", "serial", "customer"}};
    for (const auto& u : rows) {
        cells.push_back({u.number, u.issued_at, u.station, u.session, u.role, u.instrument_serial,
                         or_dash(u.customer)});
    }
    return aligned(cells);
}

std::string table_of(const std::vector<Refusal>& rows) {
    std::vector<std::vector<std::string>> cells{
        {"last refused", "station", "session", "made on", "journal", "reason"}};
    for (const auto& f : rows) {
        cells.push_back(
            {f.last_at, f.station, f.session, or_dash(f.stated_station), f.journal_path, f.reason});
    }
    return aligned(cells);
}

}  // namespace gyrocal::records
