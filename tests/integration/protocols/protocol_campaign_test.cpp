// The full clause 7 campaign (procedures/clause7/full.yaml) run by runner::Runner on a
// VirtualClock twice, with the same simulator truth and seed (config/sim.yaml):
//   - over the drivers' real protocols: modbus-turntable on Modbus TCP (loopback, the shipped
//     register map), socketcan-gyro on the CAN socketpair carrier, host-trigger targeting the
//     gyro (a CAN SYNC per trigger; the table's position latch is read back over Modbus);
//   - on the in-process sim-* devices of config/sim.yaml.
// See tests/support/campaign.hpp for how each station is put together.
//
// What is guaranteed, and checked here:
//   1. The two paths take every reading at the same station time, to the nanosecond: no
//      driver lets virtual time pass while the answer it waits for is already there (or on
//      its way over a local socket), so the runner's schedule is the same on both.
//   2. Hence both sample the same physics: the gyro counts are identical, and so is the table
//      angle (the latch travels as a float64 register, exactly).
//   3. The one difference is the CAN wire's quantisation of the DAQ's angle: nano-degrees,
//      rounded, so each gyro_deg agrees to q = 0.5e-9 deg (plus 1e-12 deg for the
//      arithmetic), and an average of such readings too. Propagated through the formulas
//      (docs/metrology.md "The formulas"), the results agree within:
//        K, Ki, Kl      exactly, up to the floating-point noise of t_s (≤ 1e-9 counts/deg):
//                       they come from counts, angles and times only;
//        E, every Eᵢ    3600·q = 1.8e-6″ (Eᵢ = Mᵢ − Sᵢ);
//        R, every Rᵢ    √(n/(n−1))·3600·q (a standard deviation moves at most by the RMS of
//                       the changes, n = 10 repeats);
//        U, u_c         k·ΔR (the Type B inputs are the station's, the same), k = 2;
//        Cv, Cg         100·3q / 30° (in %: |ΔM_c − ΔM_ref|/|M_ref| plus the change of the
//                       denominator, the smallest reference angle 30°);
//        Bs             √(15/14)·q / T (T = 70 min between the first and last of 15 readings).
//      The reported (rounded) U and u_c are equal.
// The noise processes of the simulator are counter-based (indexed by their 10 ms step, not by
// the calls made), so no other difference exists; were the paths ever to read at different
// station times, check 1 fails first and names the reading.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "campaign.hpp"

namespace gyrocal::test {
namespace {

using json = nlohmann::ordered_json;

constexpr double kWireQuantumDeg = 0.5e-9 + 1e-12;  // half a nano-degree, plus arithmetic
constexpr double kArcsecPerDeg = 3600.0;

double num(const json& j) {
    return j.get<double>();
}

class ProtocolCampaign : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        const auto full = source_dir() / "procedures/clause7/full.yaml";
        protocols_ = new CampaignOutcome(run_campaign(full, CampaignPath::protocols));
        in_process_ = new CampaignOutcome(run_campaign(full, CampaignPath::in_process));
        protocols_decoupled_ =
            new CampaignOutcome(run_campaign(full, CampaignPath::protocols_decoupled));
        in_process_decoupled_ =
            new CampaignOutcome(run_campaign(full, CampaignPath::in_process_decoupled));
    }
    static void TearDownTestSuite() {
        for (CampaignOutcome** o :
             {&protocols_, &in_process_, &protocols_decoupled_, &in_process_decoupled_}) {
            delete *o;
            *o = nullptr;
        }
    }
    static CampaignOutcome* protocols_;
    static CampaignOutcome* in_process_;
    static CampaignOutcome* protocols_decoupled_;
    static CampaignOutcome* in_process_decoupled_;
};

CampaignOutcome* ProtocolCampaign::protocols_ = nullptr;
CampaignOutcome* ProtocolCampaign::in_process_ = nullptr;
CampaignOutcome* ProtocolCampaign::protocols_decoupled_ = nullptr;
CampaignOutcome* ProtocolCampaign::in_process_decoupled_ = nullptr;

TEST_F(ProtocolCampaign, BothPathsCompleteTheWholeCampaign) {
    ASSERT_FALSE(protocols_->error) << protocols_->error->describe();
    ASSERT_FALSE(in_process_->error) << in_process_->error->describe();
    // 6 K runs, 15 Bs readings, 10 × 12 for 7.5, 7 × 12 more rates, 2 × 12 more pointings.
    EXPECT_EQ(protocols_->readings.size(), 6U + 15U + 120U + 84U + 24U);
    EXPECT_EQ(protocols_->readings.size(), in_process_->readings.size());
    EXPECT_EQ(protocols_->station_s, in_process_->station_s);
    for (const auto& j : {protocols_->results, in_process_->results}) {
        for (const char* item : {"K", "Kl", "Bs", "E", "R", "Cv", "Cg", "uncertainty"}) {
            EXPECT_TRUE(j[item].is_object()) << item << " missing";
        }
    }
}

TEST_F(ProtocolCampaign, EveryReadingIsTakenAtTheSameStationTime) {
    ASSERT_EQ(protocols_->readings.size(), in_process_->readings.size());
    ASSERT_EQ(protocols_->reading_station_s.size(), in_process_->reading_station_s.size());
    for (std::size_t i = 0; i < protocols_->readings.size(); ++i) {
        const auto& p = protocols_->readings[i];
        const auto& s = in_process_->readings[i];
        SCOPED_TRACE("reading " + std::to_string(i + 1) + " (" + p.row.describe() + ")");
        ASSERT_EQ(protocols_->reading_station_s[i], in_process_->reading_station_s[i]);
        EXPECT_EQ(p.item, s.item);
        EXPECT_EQ(p.repeat, s.repeat);
        EXPECT_EQ(p.rate_deg_s, s.rate_deg_s);
        EXPECT_EQ(p.pointing, s.pointing);
        EXPECT_EQ(p.point_deg, s.point_deg);
        EXPECT_EQ(p.gyro_counts, s.gyro_counts);
        EXPECT_EQ(p.table_deg, s.table_deg);
        ASSERT_TRUE(p.t_s && s.t_s);
        EXPECT_NEAR(*p.t_s, *s.t_s, 1e-9);
        ASSERT_TRUE(p.gyro_deg && s.gyro_deg);
        EXPECT_NEAR(*p.gyro_deg, *s.gyro_deg, kWireQuantumDeg);
    }
}

TEST_F(ProtocolCampaign, TheResultsAgreeWithinTheWireQuantisation) {
    const json& p = protocols_->results;
    const json& s = in_process_->results;
    ASSERT_TRUE(p["K"].is_object() && s["K"].is_object());

    // K and Kl: counts, nominal angles and times only.
    EXPECT_NEAR(num(p["K"]["value"]), num(s["K"]["value"]), 1e-9);
    ASSERT_EQ(p["K"]["Ki"].size(), s["K"]["Ki"].size());
    for (std::size_t i = 0; i < p["K"]["Ki"].size(); ++i) {
        EXPECT_NEAR(num(p["K"]["Ki"][i]), num(s["K"]["Ki"][i]), 1e-9) << "K" << i + 1;
    }
    EXPECT_NEAR(num(p["Kl"]["value"]), num(s["Kl"]["value"]), 1e-12);

    // E: Mᵢ − Sᵢ, with Sᵢ identical.
    const double e_tol = kArcsecPerDeg * kWireQuantumDeg;
    EXPECT_NEAR(num(p["E"]["value"]), num(s["E"]["value"]), e_tol);
    ASSERT_EQ(p["E"]["points"].size(), 12U);
    for (std::size_t i = 0; i < 12; ++i) {
        EXPECT_NEAR(num(p["E"]["points"][i]["E_arcsec"]), num(s["E"]["points"][i]["E_arcsec"]),
                    e_tol);
    }

    // R: a standard deviation of 10 repeats.
    const double r_tol = std::sqrt(10.0 / 9.0) * e_tol;
    EXPECT_NEAR(num(p["R"]["value"]), num(s["R"]["value"]), r_tol);
    for (std::size_t i = 0; i < p["R"]["points"].size(); ++i) {
        EXPECT_NEAR(num(p["R"]["points"][i]["R_arcsec"]), num(s["R"]["points"][i]["R_arcsec"]),
                    r_tol);
    }

    // U and u_c: only u(r) = R differs.
    const json& pu = p["uncertainty"];
    const json& su = s["uncertainty"];
    EXPECT_NEAR(num(pu["uc_arcsec"]), num(su["uc_arcsec"]), r_tol);
    EXPECT_NEAR(num(pu["U_arcsec"]), num(su["U_arcsec"]), num(su["k"]) * r_tol);
    EXPECT_EQ(pu["reported"], su["reported"]);

    // Cv and Cg: relative differences of angles of at least 30°, in %.
    const double c_tol = 100.0 * 3.0 * kWireQuantumDeg / 30.0;
    for (const char* item : {"Cv", "Cg"}) {
        EXPECT_NEAR(num(p[item]["value"]), num(s[item]["value"]), c_tol) << item;
        EXPECT_NEAR(num(p[item]["range"]), num(s[item]["range"]), c_tol) << item;
        EXPECT_EQ(p[item]["worst"], s[item]["worst"]) << item;
    }

    // Bs: s(M)/T over 15 readings 70 min apart end to end.
    const double span_h = num(s["Bs"]["span_h"]);
    EXPECT_EQ(p["Bs"]["span_h"], s["Bs"]["span_h"]);
    const double bs_tol = std::sqrt(15.0 / 14.0) * kWireQuantumDeg / span_h;
    EXPECT_NEAR(num(p["Bs"]["value"]), num(s["Bs"]["value"]), bs_tol);
    EXPECT_NEAR(num(p["Bs"]["range_based"]), num(s["Bs"]["range_based"]),
                2.0 * kWireQuantumDeg / span_h);

    // For the record (ctest -V): each figure by both paths and their difference.
    const auto show = [](const char* what, const json& a, const json& b, const char* unit) {
        std::printf("%-3s %.10g / %.10g %s (difference %.2g)\n", what, num(a), num(b), unit,
                    num(a) - num(b));
    };
    std::printf("protocols / in-process:\n");
    show("K", p["K"]["value"], s["K"]["value"], "counts/deg");
    show("Kl", p["Kl"]["value"], s["Kl"]["value"], "%");
    show("Bs", p["Bs"]["value"], s["Bs"]["value"], "deg/h");
    show("E", p["E"]["value"], s["E"]["value"], "arcsec");
    show("R", p["R"]["value"], s["R"]["value"], "arcsec");
    show("Cv", p["Cv"]["value"], s["Cv"]["value"], "%");
    show("Cg", p["Cg"]["value"], s["Cg"]["value"], "%");
    show("U", pu["U_arcsec"], su["U_arcsec"], "arcsec (k = 2)");
}

TEST_F(ProtocolCampaign, TheRunnerRaisesTheSameFlags) {
    // The protocol station has no environment sensor (see campaign.hpp): its flags are the
    // in-process ones plus "no environment sensor" at each check_environment.
    std::vector<std::string> p;
    std::vector<std::string> s;
    for (const auto& f : protocols_->flags) {
        if (f.code != "environment") {
            p.push_back(f.code + ": " + f.message);
        }
    }
    for (const auto& f : in_process_->flags) {
        s.push_back(f.code + ": " + f.message);
    }
    EXPECT_EQ(p, s);
}

// The trigger contract (docs/devices.md "Trigger contract", issue 10): with the simulator
// decoupled, a host-trigger reaches the gyro by its software trigger and the table by its latch
// command, on the in-process devices and over the protocols (a CAN SYNC, then Modbus command 9).
// Both are sent at the trigger's instant of station time, so each reading is the coupled one: the
// same station time, the same counts and the same latched angle, and no reading is flagged
// table_unlatched or sample_retried (a latch that never came would be read and flagged).
TEST_F(ProtocolCampaign, AHostTriggerOnADecoupledSimulatorTakesTheCoupledReadings) {
    for (const auto& [decoupled, coupled] : {std::pair{protocols_decoupled_, protocols_},
                                             std::pair{in_process_decoupled_, in_process_}}) {
        ASSERT_FALSE(decoupled->error) << decoupled->error->describe();
        ASSERT_EQ(decoupled->readings.size(), coupled->readings.size());
        EXPECT_EQ(decoupled->station_s, coupled->station_s);
        for (std::size_t i = 0; i < coupled->readings.size(); ++i) {
            const auto& d = decoupled->readings[i];
            const auto& c = coupled->readings[i];
            SCOPED_TRACE("reading " + std::to_string(i + 1) + " (" + c.row.describe() + ")");
            ASSERT_EQ(decoupled->reading_station_s[i], coupled->reading_station_s[i]);
            EXPECT_EQ(d.gyro_counts, c.gyro_counts);
            EXPECT_EQ(d.table_deg, c.table_deg);
            EXPECT_EQ(d.gyro_deg, c.gyro_deg);
        }
        std::vector<std::string> d;
        std::vector<std::string> c;
        for (const auto& f : decoupled->flags) {
            EXPECT_NE(f.code, "table_unlatched") << f.message;
            EXPECT_NE(f.code, "sample_retried") << f.message;
            d.push_back(f.code + ": " + f.message);
        }
        for (const auto& f : coupled->flags) {
            c.push_back(f.code + ": " + f.message);
        }
        EXPECT_EQ(d, c);
        EXPECT_EQ(decoupled->results.dump(), coupled->results.dump());
    }
}

}  // namespace
}  // namespace gyrocal::test
