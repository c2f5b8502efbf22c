// The certificate's Cv and Cg plots draw the analysis's own relative changes (issue 23.1): each
// curve is checked against the changes worked out here from the example campaign's CSV, read
// with a parser of this test's own, and with the raw readings withheld from the report.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "gyrocal/analysis/analyze.hpp"
#include "gyrocal/analysis/raw_readings.hpp"
#include "gyrocal/report/certificate_pdf.hpp"
#include "gyrocal/station/station.hpp"
#include "pdf_plots.hpp"

namespace gyrocal::report {
namespace {

const std::string kData = std::string{GYROCAL_TEST_DATA_DIR} + "/example-session.csv";
const std::string kStation = std::string{GYROCAL_TEST_DATA_DIR} + "/example-station.yaml";

// E readings of the first repeat at each (rate, pointing): point → M (°), from the CSV's
// columns item,repeat,rate_deg_s,pointing,point_deg,t_s,table_deg,gyro_counts,gyro_deg.
using Key = std::pair<std::string, std::string>;  // rate text, pointing
std::map<Key, std::map<double, double>> first_repeats() {
    std::ifstream in(kData);
    std::map<Key, std::pair<int, std::map<double, double>>> by;
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("E,", 0) != 0) {
            continue;
        }
        std::vector<std::string> f;
        std::stringstream ss(line);
        for (std::string cell; std::getline(ss, cell, ',');) {
            f.push_back(cell);
        }
        const int repeat = std::stoi(f[1]);
        auto& [rep, points] = by[{f[2], f[3]}];
        if (points.empty() || repeat < rep) {
            rep = repeat;
            points.clear();
        }
        if (repeat == rep) {
            points[std::stod(f[4])] = std::stod(f[8]);
        }
    }
    std::map<Key, std::map<double, double>> out;
    for (auto& [k, v] : by) {
        out[k] = v.second;
    }
    return out;
}

const pdf::Plot* find_plot(const std::vector<pdf::Plot>& plots, const std::string& start) {
    for (const auto& p : plots) {
        if (p.title.rfind(start, 0) == 0) {
            return &p;
        }
    }
    return nullptr;
}

// |M_c,i − M_ref,i| / |M_ref,i| × 100 % (7.6/7.7 Decision) for one series against the plot's.
void expect_series(const pdf::Series& s, const std::map<double, double>& condition,
                   const std::map<double, double>& reference) {
    ASSERT_EQ(s.x.size(), condition.size()) << s.label;
    std::size_t i = 0;
    for (const auto& [point, m] : condition) {
        const double m_ref = reference.at(point);
        EXPECT_NEAR(s.x[i], point, 1e-12) << s.label;
        EXPECT_NEAR(s.y[i], std::fabs(m - m_ref) / std::fabs(m_ref) * 100.0, 1e-12)
            << s.label << " at " << point;
        ++i;
    }
}

TEST(CertificatePlots, CvAndCgCurvesAreTheAnalysisChangesEvenWithoutTheReadings) {
    const auto raw = analysis::read_raw_csv(kData);
    const auto result = analysis::analyze(raw, station::load_station(kStation).inputs);
    ASSERT_TRUE(result.cv && result.cg);
    CertificateInput in;
    in.result = &result;
    in.raw = nullptr;  // the curves come from the result, not from the readings
    const auto plots = pdf::make_plots(in);
    const auto data = first_repeats();
    const auto& reference = data.at({"60", "up"});

    const pdf::Plot* cv = find_plot(plots, "Rate consistency");
    ASSERT_NE(cv, nullptr);
    double cv_max = 0.0;
    ASSERT_FALSE(cv->series.empty());
    for (const auto& s : cv->series) {
        // "1 °/s" → the CSV's rate "1"
        const std::string rate = s.label.substr(0, s.label.find(' '));
        expect_series(s, data.at({rate, "up"}), reference);
        for (double y : s.y) {
            cv_max = std::max(cv_max, y);
        }
    }
    // The plot's largest change is the stated Cv (from-reference variant).
    EXPECT_NEAR(cv_max, result.cv->value(), 1e-12);

    const pdf::Plot* cg = find_plot(plots, "Pointing consistency");
    ASSERT_NE(cg, nullptr);
    ASSERT_FALSE(cg->series.empty());
    for (const auto& s : cg->series) {
        expect_series(s, data.at({"60", s.label}), reference);
    }
}

}  // namespace
}  // namespace gyrocal::report
