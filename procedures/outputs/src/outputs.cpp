#include "gyrocal/outputs/outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "gyrocal/api/sha256.hpp"
#include "gyrocal/api/yaml_reader.hpp"
#include "gyrocal/report/certificate_pdf.hpp"
#include "gyrocal/report/dcc_xml.hpp"
#include "gyrocal/report/results_json.hpp"

namespace gyrocal::outputs {

namespace {

// The station's name and place and its standards as the station file states them, and the
// laboratory, customer and status as the session gives them.
void describe(const OutputsInput& in, report::CertificateInput& cert) {
    const station::Station& station = *in.station;
    const CertificateContext& c = in.certificate;
    cert.identity.station_name = station.name;
    cert.standards = standards_used(station);
    if (c.laboratory != nullptr) {
        cert.laboratory = c.laboratory->identity;
    }
    cert.identity.place = !station.location.empty() ? station.location : cert.laboratory.address;
    cert.language = c.language;
    cert.customer = c.customer;
    cert.overrides = c.overrides;
    if (c.recalibration_interval_months) {
        cert.recalibration =
            report::RecalibrationAgreement{*c.recalibration_interval_months, "session"};
    } else if (c.laboratory != nullptr && c.laboratory->identity.recalibration_interval_months) {
        cert.recalibration = report::RecalibrationAgreement{
            *c.laboratory->identity.recalibration_interval_months, "laboratory file"};
    }
    cert.status = c.status;
    cert.identity.instrument_manufacturer = c.instrument_manufacturer;
    cert.identity.calibration_first =
        c.calibration_first.empty() ? in.identity.date : c.calibration_first;
    cert.identity.calibration_last =
        c.calibration_last.empty() ? cert.identity.calibration_first : c.calibration_last;
    cert.identity.software = software_version();
}

// The rates, ascending, and the pointings, in the order first used, of the readings.
void conditions_used(const std::vector<analysis::RawReading>& readings,
                     report::CertificateInput& cert) {
    std::set<double> rates;
    for (const auto& r : readings) {
        if (r.rate_deg_s) {
            rates.insert(*r.rate_deg_s);
        }
        if (r.pointing) {
            const std::string p{to_string(*r.pointing)};
            if (std::find(cert.pointings.begin(), cert.pointings.end(), p) ==
                cert.pointings.end()) {
                cert.pointings.push_back(p);
            }
        }
    }
    cert.rates_deg_s.assign(rates.begin(), rates.end());
}

std::vector<analysis::Flag> unique_flags(const std::vector<analysis::Flag>& flags) {
    // A resumed session replays the checks between runs; the same finding counts once.
    std::vector<analysis::Flag> out;
    for (const auto& f : flags) {
        if (std::none_of(out.begin(), out.end(), [&](const analysis::Flag& g) {
                return g.code == f.code && g.message == f.message;
            })) {
            out.push_back(f);
        }
    }
    return out;
}

// The rotation-time bounds the procedure set (issue 11.3: stated on the certificate), as the
// margin each rate's moves allow beyond θ/v: 7.4's own is 2 s at 60 °/s.
std::optional<analysis::Flag> rotation_bounds(const engine::Plan& plan) {
    std::map<double, double> margin;  // rate → max_time − θ/v of its measuring moves
    for (const auto& op : plan.ops) {
        const auto* m = std::get_if<engine::MoveTo>(&op.kind);
        if (m != nullptr && m->max_time_s && m->rate_deg_s > 0.0 && op.run != engine::kNoRun) {
            margin.emplace(m->rate_deg_s, *m->max_time_s - std::abs(m->angle_deg) / m->rate_deg_s);
        }
    }
    if (margin.empty()) {
        return std::nullopt;
    }
    std::string text =
        "rotation-time bound θ/v + margin, as the procedure sets it (7.4 gives "
        "2 s at 60 °/s only):";
    char buf[64];
    for (const auto& [rate, m] : margin) {
        std::snprintf(buf, sizeof buf, " %g °/s %.4g s;", rate, m);
        text += buf;
    }
    text.pop_back();
    return analysis::Flag{"rotation_time_bound", text};
}

// The readings the items the procedure lists are formed from, by each catalogue row's feeds
// (docs/metrology.md "Which readings feed which item", issue 23.1): K and Kl from the K runs; Bs
// from its readings; E from the first repeat at the reference rate and pointing, R from every
// repeat there, Cv and Cg from the other rates and pointings against that first repeat. A
// reading no listed item needs is left out, so an item the procedure does not analyse can
// neither fail the analysis nor show in its results. A procedure that lists no item has every
// reading analysed, as `gyrocal analyze` does.
std::vector<analysis::RawReading> readings_to_analyse(const engine::Plan& plan,
                                                      const std::vector<analysis::RawReading>& all,
                                                      const analysis::AnalysisOptions& options) {
    if (plan.analysis.empty()) {
        return all;
    }
    // The analysis's own grid: rates equal to the µ°/s are one condition.
    const auto reference_rate = [&](const analysis::RawReading& r) {
        return r.rate_deg_s && std::llround(*r.rate_deg_s * 1e6) ==
                                   std::llround(options.reference_rate_deg_s * 1e6);
    };
    const auto reference_pointing = [&](const analysis::RawReading& r) {
        return r.pointing == options.reference_pointing;
    };
    std::optional<int> first_repeat;  // at the reference conditions
    for (const auto& x : all) {
        if (x.item == analysis::Item::E && reference_rate(x) && reference_pointing(x) && x.repeat) {
            first_repeat = std::min(first_repeat.value_or(*x.repeat), *x.repeat);
        }
    }
    // Whether a feed selects reading x.
    const auto selects = [&](const results::Feed& feed, const analysis::RawReading& x) {
        if (x.item != feed.reading) {
            return false;
        }
        const bool ref = reference_rate(x) && reference_pointing(x);
        const bool ref_first = ref && x.repeat == first_repeat;
        switch (feed.selection) {
            case results::Selection::k_runs:
            case results::Selection::bs_readings:
                return true;
            case results::Selection::reference_first:
                return ref_first;
            case results::Selection::reference_repeats:
                return ref;
            case results::Selection::other_rates:
                return ref_first || (!reference_rate(x) && reference_pointing(x));
            case results::Selection::other_pointings:
                return ref_first || (reference_rate(x) && !reference_pointing(x));
            case results::Selection::none:
                return true;
        }
        return false;
    };
    const auto& catalogue = results::Catalogue::appendix_b();
    std::vector<analysis::RawReading> out;
    for (const auto& x : all) {
        const bool keep = std::any_of(
            plan.analysis.begin(), plan.analysis.end(),
            [&](engine::AnalysisItem item) { return selects(catalogue.at(item).feeds, x); });
        if (keep) {
            out.push_back(x);
        }
    }
    return out;
}

// What the record says of the readings the procedure's items do not analyse.
std::optional<analysis::Flag> readings_left_out(const engine::Plan& plan, std::size_t analysed,
                                                std::size_t taken) {
    if (analysed == taken) {
        return std::nullopt;
    }
    std::string items;
    for (const auto item : plan.analysis) {
        items += (items.empty() ? "" : ", ") + std::string{engine::to_string(item)};
    }
    return analysis::Flag{
        "readings_not_analysed",
        std::to_string(taken - analysed) + " of the " + std::to_string(taken) +
            " readings feed no item the procedure analyses (" + items +
            "): they are in raw.csv, not in these results (gyrocal analyze of raw.csv analyses "
            "every reading)"};
}

}  // namespace

std::string raw_csv(const std::string& session_id, const engine::Plan& plan,
                    const std::vector<analysis::RawReading>& readings) {
    std::ostringstream csv;
    csv << "# gyrocal raw readings: session " << session_id << ", procedure " << plan.procedure
        << "\n";
    analysis::write_raw_csv(csv, readings);
    return csv.str();
}

std::string procedure_text(const engine::Plan& plan) {
    std::string text;
    for (const auto& f : plan.files) {
        text += read_yaml_text(f);
    }
    return text;
}

std::vector<report::StandardUsed> standards_used(const station::Station& station) {
    std::vector<report::StandardUsed> out;
    for (const auto& s : station.standards) {
        report::StandardUsed used;
        used.role = s.role;
        used.name = s.role == "turntable" ? "low-speed turntable (clause 6.1)"
                    : s.role == "trigger" ? "trigger timer (clause 6.1)"
                                          : "environment sensor (clause 6.2)";
        used.manufacturer = s.manufacturer;
        used.model = s.model;
        used.serial = s.serial;
        used.certificate = s.certificate;
        used.calibrated_by = s.calibrated_by;
        used.due = s.due;
        out.push_back(std::move(used));
    }
    return out;
}

std::string software_version() {
    return std::string{"gyrocal "} + GYROCAL_RELEASE;
}

std::string utc_date() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[16];
    std::strftime(buf, sizeof buf, "%Y-%m-%d", &tm);
    return buf;
}

Result<Outputs> make_outputs(const OutputsInput& in) {
    const engine::Plan& plan = *in.plan;
    Outputs out;
    analysis::RawDataSet data;
    data.source = "raw.csv";
    data.readings = in.readings;
    // Each reading's row is its line in raw.csv (after the comment and the header), whichever
    // path the readings came by.
    for (std::size_t i = 0; i < data.readings.size(); ++i) {
        data.readings[i].row = SourceLocation{"raw.csv", static_cast<int>(i + 3), 1};
    }
    out.raw_csv = raw_csv(in.identity.id, plan, data.readings);

    const station::Station& station = *in.station;
    const analysis::StationInputs& inputs = station.inputs;
    analysis::AnalysisOptions options;
    options.consistency = plan.consistency == "range"
                              ? metrology::ConsistencyVariant::range
                              : metrology::ConsistencyVariant::from_reference;
    options.reading_flags = false;  // the runner's own, with what it measured, follow below
    options.static_record = in.static_record;
    analysis::RawDataSet analysed;
    analysed.source = data.source;
    analysed.readings = readings_to_analyse(plan, data.readings, options);
    out.analysed = analysis::analyze(analysed, inputs, options);
    out.analysed.rows = data.readings.size();  // raw.csv's, the readings left out included
    for (const auto& f : unique_flags(in.flags)) {
        // The analysis raises every late reading from raw.csv's t_s itself, on the runner's
        // convention (docs/metrology.md "Read delay"), so `gyrocal analyze raw.csv` gives these
        // flags too.
        if (f.code == "earth_rate_compensation") {
            out.analysed.records.push_back(f);
        } else if (f.code != "read_delay") {
            out.analysed.flags.push_back(f);
        }
    }
    if (auto bounds = rotation_bounds(plan)) {
        out.analysed.records.push_back(std::move(*bounds));
    }
    if (auto left_out = readings_left_out(plan, analysed.readings.size(), data.readings.size())) {
        out.analysed.records.push_back(std::move(*left_out));
    }
    nlohmann::ordered_json j = report::results_json(out.analysed);
    const std::string procedure_hash = sha256_hex(in.procedure_text);
    const auto& c = in.conditions;
    const auto opt = [](const std::optional<double>& v) {
        return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
    };
    j["session"] = {
        {"id", in.identity.id},
        {"instrument",
         {{"model", in.identity.instrument_model}, {"serial", in.identity.instrument_serial}}},
        {"operator", in.identity.operator_name},
        {"date", in.identity.date},
        {"station", {{"file", station.file}, {"sha256", station.sha256}}},
        {"procedure",
         {{"name", plan.procedure}, {"files", plan.files}, {"sha256", procedure_hash}}},
        {"clock", in.virtual_clock ? "virtual" : "real"},
        {"station_time_s", in.station_time_s},
        {"readings", data.readings.size()},
        {"conditions",
         {{"temperature_min_c", opt(c.temperature_min_c)},
          {"temperature_max_c", opt(c.temperature_max_c)},
          {"humidity_min_pct", opt(c.humidity_min_pct)},
          {"humidity_max_pct", opt(c.humidity_max_pct)}}}};
    const CertificateContext& cc = in.certificate;
    j["session"]["instrument"]["manufacturer"] = cc.instrument_manufacturer;
    j["session"]["raw_csv_sha256"] = sha256_hex(out.raw_csv);
    j["session"]["software"] = software_version();
    j["session"]["customer"] = {{"name", cc.customer.name}, {"address", cc.customer.address}};
    j["session"]["laboratory"] =
        cc.laboratory == nullptr ? nlohmann::ordered_json(nullptr)
                                 : nlohmann::ordered_json{{"name", cc.laboratory->identity.name},
                                                          {"file", cc.laboratory->file},
                                                          {"sha256", cc.laboratory->sha256}};
    nlohmann::ordered_json standards = nlohmann::ordered_json::array();
    for (const auto& st : station.standards) {
        standards.push_back({{"role", st.role},
                             {"manufacturer", st.manufacturer},
                             {"model", st.model},
                             {"serial", st.serial},
                             {"certificate", st.certificate},
                             {"calibrated_by", st.calibrated_by},
                             {"due", st.due}});
    }
    j["session"]["standards"] = std::move(standards);
    nlohmann::ordered_json overrides = nlohmann::ordered_json::array();
    for (const auto& o : cc.overrides) {
        overrides.push_back({{"what", o.what}, {"reason", o.reason}, {"by", o.by}});
    }
    j["session"]["overrides"] = std::move(overrides);
    j["certificate"] = {{"issued", cc.status.issued},
                        {"number", cc.status.number},
                        {"issue_date", cc.status.issue_date},
                        {"signatory", cc.status.signatory.name},
                        {"replaces", cc.status.replaces},
                        {"correction", cc.status.correction},
                        {"language", report::to_string(cc.language)}};
    out.results_json = j.dump(2) + "\n";

    report::CertificateInput cert;
    cert.identity.session_id = in.identity.id;
    cert.identity.instrument_model = in.identity.instrument_model;
    cert.identity.instrument_serial = in.identity.instrument_serial;
    cert.identity.operator_name = in.identity.operator_name;
    cert.identity.date = in.identity.date;
    cert.identity.procedure = plan.procedure;
    cert.identity.procedure_hash = "sha256:" + procedure_hash;
    cert.conditions = {c.temperature_min_c, c.temperature_max_c, c.humidity_min_pct,
                       c.humidity_max_pct};
    describe(in, cert);
    conditions_used(data.readings, cert);
    cert.identity.raw_sha256 = sha256_hex(out.raw_csv);
    cert.identity.station_key_fingerprint = in.certificate.station_key_fingerprint;
    cert.result = &out.analysed;
    cert.raw = &analysed;
    auto pdf = report::render_certificate_pdf(cert);
    if (!pdf) {
        return pdf.error();
    }
    out.certificate_pdf = std::move(pdf).value();
    try {
        out.certificate_xml = report::dcc_xml(cert, out.certificate_pdf);
    } catch (const report::DccError& e) {
        return make_error(Errc::invalid_argument, e.what());
    }
    return out;
}

}  // namespace gyrocal::outputs
