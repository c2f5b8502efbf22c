// Units and expressions of the procedure language.

#include "gyrocal/engine/expression.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>

namespace gyrocal::engine {
namespace {

using ::testing::HasSubstr;

struct Vars {
    std::map<std::string, Value, std::less<>> values;
    VariableLookup lookup() const {
        return [this](std::string_view name) -> const Value* {
            const auto it = values.find(name);
            return it == values.end() ? nullptr : &it->second;
        };
    }
};

Quantity eval_ok(std::string_view text, const Vars& vars = {}) {
    const Evaluation ev = evaluate(text, vars.lookup());
    EXPECT_TRUE(ev.errors.empty()) << text << ": " << ev.errors.front().message;
    EXPECT_TRUE(ev.value && std::holds_alternative<Quantity>(*ev.value)) << text;
    return ev.value ? std::get<Quantity>(*ev.value) : Quantity{};
}

TEST(Units, ParseSimpleAndCompound) {
    EXPECT_EQ(parse_unit("deg")->dim, kAngle);
    EXPECT_EQ(parse_unit("deg/s")->dim, kRate);
    EXPECT_EQ(parse_unit("deg/s^2")->dim, kAcceleration);
    EXPECT_EQ(parse_unit("degC/h")->dim, kTemperatureRate);
    EXPECT_DOUBLE_EQ(parse_unit("min")->scale, 60.0);
    EXPECT_DOUBLE_EQ(parse_unit("h")->scale, 3600.0);
    EXPECT_DOUBLE_EQ(parse_unit("arcsec")->scale, 1.0 / 3600.0);
    // deg/h = 1 deg per 3600 s.
    EXPECT_DOUBLE_EQ(parse_unit("deg/h")->scale, 1.0 / 3600.0);
    EXPECT_FALSE(parse_unit("furlong"));
    EXPECT_FALSE(parse_unit("deg/"));
}

TEST(Expressions, QuantitiesWithUnits) {
    const Quantity rate = eval_ok("60 deg/s");
    EXPECT_EQ(rate.dim, kRate);
    EXPECT_DOUBLE_EQ(rate.value, 60.0);
    EXPECT_DOUBLE_EQ(eval_ok("2 s").value, 2.0);
    EXPECT_DOUBLE_EQ(eval_ok("5 min").value, 300.0);  // 5 × 60 s
    EXPECT_DOUBLE_EQ(eval_ok("1 h").value, 3600.0);
    EXPECT_DOUBLE_EQ(eval_ok("30 deg").value, 30.0);
    EXPECT_DOUBLE_EQ(eval_ok("0.5 arcsec").value, 0.5 / 3600.0);  // in degrees
    const Quantity slow = eval_ok("15 deg/h");
    EXPECT_EQ(slow.dim, kRate);
    EXPECT_DOUBLE_EQ(slow.value, 15.0 / 3600.0);  // deg/s
    EXPECT_DOUBLE_EQ(eval_ok("60 \u00b0").value, 60.0);
    EXPECT_FALSE(eval_ok("12").has_unit);
    EXPECT_EQ(eval_ok("12").dim, kNumber);
}

TEST(Expressions, ArithmeticWithVariables) {
    Vars v;
    v.values["stop"] = Quantity{90.0, kAngle, true};
    v.values["rate"] = Quantity{60.0, kRate, true};
    // 2 s + 90° / 60 °/s = 2 + 1.5 = 3.5 s
    const Quantity t = eval_ok("2 s + $stop / $rate", v);
    EXPECT_EQ(t.dim, kTime);
    EXPECT_DOUBLE_EQ(t.value, 3.5);
    // (1 + 2) × 3 s = 9 s; 5 min − 1 s = 299 s; −5 deg
    EXPECT_DOUBLE_EQ(eval_ok("(1 + 2) * 3 s").value, 9.0);
    EXPECT_DOUBLE_EQ(eval_ok("5 min - 1 s").value, 299.0);
    EXPECT_DOUBLE_EQ(eval_ok("-5 deg").value, -5.0);
    // 360° / 2 min = 3 °/s
    const Quantity r = eval_ok("360 deg / 2 min");
    EXPECT_EQ(r.dim, kRate);
    EXPECT_DOUBLE_EQ(r.value, 3.0);
}

TEST(Expressions, WordsAndWordVariables) {
    Vars v;
    v.values["pointing"] = std::string{"north"};
    const Evaluation up = evaluate("up", v.lookup());
    ASSERT_TRUE(up.value);
    EXPECT_EQ(std::get<std::string>(*up.value), "up");
    const Evaluation p = evaluate("$pointing", v.lookup());
    ASSERT_TRUE(p.value);
    EXPECT_EQ(std::get<std::string>(*p.value), "north");
}

TEST(Expressions, ErrorsAtTheirOffset) {
    const Vars none;
    // "2 s + 3 deg": the '+' is at offset 4.
    Evaluation ev = evaluate("2 s + 3 deg", none.lookup());
    ASSERT_EQ(ev.errors.size(), 1U);
    EXPECT_EQ(ev.errors[0].offset, 4U);
    EXPECT_THAT(ev.errors[0].message, HasSubstr("cannot add an angle"));
    EXPECT_FALSE(ev.value);
    // Both undefined variables are reported: offsets 0 and 5.
    ev = evaluate("$a + $b", none.lookup());
    ASSERT_EQ(ev.errors.size(), 2U);
    EXPECT_EQ(ev.errors[0].offset, 0U);
    EXPECT_EQ(ev.errors[1].offset, 5U);
    EXPECT_THAT(ev.errors[1].message, HasSubstr("undefined variable '$b'"));
    // "2 furlong": the unit starts at offset 2.
    ev = evaluate("2 furlong", none.lookup());
    ASSERT_EQ(ev.errors.size(), 1U);
    EXPECT_EQ(ev.errors[0].offset, 2U);
    EXPECT_THAT(ev.errors[0].message, HasSubstr("unknown unit 'furlong'"));
    ev = evaluate("(2 s", none.lookup());
    ASSERT_EQ(ev.errors.size(), 1U);
    EXPECT_THAT(ev.errors[0].message, HasSubstr("unclosed"));
    ev = evaluate("1 s / 0", none.lookup());
    ASSERT_EQ(ev.errors.size(), 1U);
    EXPECT_THAT(ev.errors[0].message, HasSubstr("division by zero"));
}

}  // namespace
}  // namespace gyrocal::engine
