#include "gyrocal/analysis/station_inputs.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gyrocal/api/diagnostic.hpp"
#include "temp_file.hpp"

namespace gyrocal::analysis {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::filesystem::path& p) {
    try {
        load_station_inputs(p);
    } catch (const InputError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected InputError for " << p;
    return {};
}

TEST(StationInputs, ReadsEveryTypeBInputAndTheLatitude) {
    test::TempDir dir;
    const auto p = dir.write("station.yaml", R"(station: { name: bay 2 }
site:
  latitude_deg: 39.9
turntable:
  mpe_arcsec: 0.2
  driver: modbus-turntable   # other keys belong to the drivers and are left alone
gyro:
  tilt_deg: 0.05
  drift_deg_h: 0.01
procedure:
  max_read_delay_s: 20
)");
    const StationInputs s = load_station_inputs(p);
    EXPECT_EQ(s.table_mpe_arcsec, 0.2);
    EXPECT_EQ(s.tilt_deg, 0.05);
    EXPECT_EQ(s.drift_deg_h, 0.01);
    EXPECT_EQ(s.max_read_delay_s, 20.0);
    ASSERT_TRUE(s.latitude_deg.has_value());
    EXPECT_EQ(*s.latitude_deg, 39.9);
    for (const auto& input : s.provenance()) {
        EXPECT_TRUE(input.from_station) << input.key;
    }
}

TEST(StationInputs, AbsentKeysKeepAppendixAFiguresAndSaySo) {
    test::TempDir dir;
    const StationInputs s =
        load_station_inputs(dir.write("s.yaml", "turntable:\n  mpe_arcsec: 0.3\n"));
    EXPECT_EQ(s.table_mpe_arcsec, 0.3);
    // Appendix A: ψ = 0.1°, 0.005 °/h, 0.5 min.
    EXPECT_EQ(s.tilt_deg, 0.1);
    EXPECT_EQ(s.drift_deg_h, 0.005);
    EXPECT_EQ(s.max_read_delay_s, 30.0);
    EXPECT_FALSE(s.latitude_deg.has_value());
    const auto prov = s.provenance();
    ASSERT_EQ(prov.size(), 4U);  // no latitude entry
    EXPECT_TRUE(prov[0].from_station);
    EXPECT_FALSE(prov[1].from_station);
}

TEST(StationInputs, NonNumericValueNamesLineColumnAndKey) {
    test::TempDir dir;
    const auto p = dir.write("s.yaml", "gyro:\n  tilt_deg: abc\n");
    // Line 2, "  tilt_deg: " is 12 characters: the value starts at column 13.
    EXPECT_THAT(error_of(p),
                HasSubstr(p.string() + ":2:13: gyro.tilt_deg: expected a number, got 'abc'"));
}

TEST(StationInputs, OutOfRangeValuesAreErrors) {
    test::TempDir dir;
    const auto p = dir.write("s.yaml", "site:\n  latitude_deg: 91\nturntable:\n  mpe_arcsec: -1\n");
    const std::string e = error_of(p);
    EXPECT_THAT(e, HasSubstr(":2:17: site.latitude_deg: value 91 out of range"));
    EXPECT_THAT(e, HasSubstr(":4:15: turntable.mpe_arcsec: value -1 out of range"));
}

TEST(StationInputs, MisspeltAndDuplicateKeysAreErrors) {
    // A typo must not fall back silently to Appendix A's figure.
    test::TempDir dir;
    const auto p = dir.write("s.yaml",
                             "turntable:\n  mpe_arcsecs: 0.2\nturntabel:\n  mpe_arcsec: 0.2\n"
                             "gyro:\n  tilt_deg: 0.1\n  tilt_deg: 0.2\n");
    const std::string e = error_of(p);
    EXPECT_THAT(e, HasSubstr(":2:3: turntable.mpe_arcsecs: unknown key"));
    EXPECT_THAT(e, HasSubstr(":3:1: turntabel: unknown key"));
    EXPECT_THAT(e, HasSubstr(":7:3: gyro.tilt_deg: duplicate key"));
}

TEST(StationInputs, SectionThatIsNotAMappingIsAnError) {
    test::TempDir dir;
    const auto p = dir.write("s.yaml", "gyro: 5\n");
    EXPECT_THAT(error_of(p), HasSubstr(":1:7: gyro: expected a mapping"));
}

TEST(StationInputs, YamlSyntaxErrorNamesItsPlace) {
    test::TempDir dir;
    const auto p = dir.write("s.yaml", "gyro:\n  tilt_deg: [0.1\n");
    EXPECT_THAT(error_of(p), HasSubstr(p.string() + ":"));
    EXPECT_THAT(error_of(p), HasSubstr("YAML syntax"));
}

TEST(StationInputs, NonMappingFileAndUnreadableFileAreErrors) {
    test::TempDir dir;
    EXPECT_THAT(error_of(dir.write("s.yaml", "- a\n- b\n")),
                HasSubstr("a station file is a YAML mapping"));
    EXPECT_THAT(error_of(dir.path() / "missing.yaml"), HasSubstr("missing.yaml: cannot open"));
}

}  // namespace
}  // namespace gyrocal::analysis
