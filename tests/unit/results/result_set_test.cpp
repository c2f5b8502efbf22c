// The statement of a result, the same text in every output (issue 23.2): value with its U and
// k to U's last digit, U rounded up to two significant digits (JJF 1059.1 §5.3.8), never in
// e-notation; a value below its U stated the same way. Every expected text is worked out by
// hand in the comment beside it.

#include "gyrocal/results/result_set.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace gyrocal::results {
namespace {

const ItemDefinition& row(ItemId id) {
    return Catalogue::appendix_b().at(id);
}

TEST(Statement, BelowItsUIsStatedLikeAnyValue) {
    // Cv = 0.000559 %, u = 0.00032 %, k = 2: U = 0.00064 % (two digits, exact), whose last
    // digit is 0.00001 %: 0.000559 → 0.00056. 0.00056 < 0.00064: below its U.
    const ItemResult cv = make_item(row(ItemId::Cv), {0.000559, 0.00032, 2.0, {}, {}, {}});
    EXPECT_DOUBLE_EQ(cv.uncertainty->expanded, 0.00064);
    EXPECT_DOUBLE_EQ(cv.quantum, 0.00001);
    EXPECT_EQ(cv.decimals, 5);
    EXPECT_TRUE(cv.below_u);
    EXPECT_EQ(statement(cv, Language::en), "0.00056 % (U = 0.00064 %, k = 2)");
    EXPECT_EQ(statement(cv, Language::zh), "0.00056 % (U = 0.00064 %, k = 2)");
    EXPECT_FALSE(below_u_remark(cv, Language::en).empty());
    EXPECT_FALSE(below_u_remark(cv, Language::zh).empty());
}

TEST(Statement, NoENotationForASmallValue) {
    // Cg = 8.98e-05 % with the same U = 0.00064 %: to 0.00001 % it is 0.00009 %.
    const ItemResult cg = make_item(row(ItemId::Cg), {8.98e-05, 0.00032, 2.0, {}, {}, {}});
    EXPECT_EQ(statement(cg, Language::en), "0.00009 % (U = 0.00064 %, k = 2)");
    // Without an uncertainty, three significant digits, still fixed-point: 0.0000898 %.
    const ItemResult bare = make_item(row(ItemId::Cg), {8.98e-05, {}, 2.0, {}, {}, {}});
    EXPECT_EQ(value_text(bare, Language::en), "0.0000898 %");
}

TEST(Statement, UIsRoundedUpAndTheValueToItsLastDigit) {
    // E = 0.2734″, u_c = 0.1451″: k·u_c = 0.2902″, rounded up to two digits 0.30″; the value
    // to 0.01″ is 0.27″, with E's ± (a bound on |Eᵢ|). No space before ″.
    const ItemResult e = make_item(row(ItemId::E), {0.2734, 0.1451, 2.0, {}, {}, {}});
    EXPECT_DOUBLE_EQ(e.uncertainty->expanded, 0.30);
    EXPECT_NEAR(e.uncertainty->unrounded, 0.2902, 1e-12);
    EXPECT_EQ(statement(e, Language::en), "±0.27″ (U = 0.30″, k = 2)");
    // K = 2768.01234 counts/°, u = 0.0123: U = 0.0246 → 0.025, last digit 0.001.
    const ItemResult k = make_item(row(ItemId::K), {2768.01234, 0.0123, 2.0, {}, {}, {}});
    EXPECT_EQ(statement(k, Language::en), "2768.012 counts/° (U = 0.025 counts/°, k = 2)");
    EXPECT_FALSE(k.below_u);
    // Bs = 0.00314 °/h, u = 0.0006: U = 0.0012 °/h, last digit 0.0001: 0.0031 °/h.
    const ItemResult bs = make_item(row(ItemId::Bs), {0.00314, 0.0006, 2.0, {}, {}, {}});
    EXPECT_EQ(statement(bs, Language::en), "0.0031 °/h (U = 0.0012 °/h, k = 2)");
}

TEST(Statement, WithoutAnUncertaintyTheValueSaysSo) {
    // Kl = 0.000255 %, no u: three significant digits, 0.000255 %.
    const ItemResult kl = make_item(row(ItemId::Kl), {0.000255, {}, 2.0, {}, {}, {}});
    EXPECT_FALSE(kl.uncertainty);
    EXPECT_FALSE(kl.below_u);
    EXPECT_EQ(statement(kl, Language::en), "0.000255 % (U not evaluated)");
    EXPECT_EQ(statement(kl, Language::zh), "0.000255 % (U 未评定)");
    // K without u: seven significant digits, 2768.012 counts/°.
    const ItemResult k = make_item(row(ItemId::K), {2768.01234, {}, 2.0, {}, {}, {}});
    EXPECT_EQ(value_text(k, Language::en), "2768.012 counts/°");
}

TEST(Statement, NotMeasured) {
    const ItemResult r = unmeasured_item(row(ItemId::R));
    EXPECT_EQ(statement(r, Language::en), "not measured");
    EXPECT_EQ(statement(r, Language::zh), "未测量");
}

TEST(Statement, MonteCarloIntervalHasAProbabilityAndNoK) {
    ItemResult e = make_item(row(ItemId::E), {0.2734, 0.1451, 2.0, {}, {}, {}});
    e.uncertainty->source = UncertaintySource::monte_carlo;
    e.uncertainty->probability = 0.95;
    EXPECT_EQ(statement(e, Language::en), "±0.27″ (U = 0.30″, p = 95 %, Monte Carlo)");
    EXPECT_EQ(statement(e, Language::zh), "±0.27″ (U = 0.30″, p = 95 %, 蒙特卡洛法)");
}

TEST(Statement, WelchGivesKPAndNuEff) {
    // u = 0.1, k = t_95(9.1) ≈ 2.2281: U = 0.22281 → 0.23″, R = 0.184″ → 0.18″.
    const ItemResult r = make_item(row(ItemId::R), {0.184, 0.1, 2.2281, 0.95, 9.1, {}});
    EXPECT_EQ(statement(r, Language::en), "0.18″ (U = 0.23″, k = 2.23, p = 95 %, ν_eff = 9.1)");
}

TEST(Statement, NamesInBothLanguages) {
    EXPECT_EQ(name_text(row(ItemId::Kl), Language::zh), "标度因数线性度 Kl");
    EXPECT_EQ(name_text(row(ItemId::Kl), Language::en), "scale-factor linearity Kl");
}

TEST(Statement, FixedTextDropsTheSignOfZero) {
    EXPECT_EQ(fixed_text(-0.001, 2), "0.00");
    EXPECT_EQ(fixed_text(-0.016, 2), "-0.02");
    EXPECT_EQ(decimals_for(0.01), 2);
    EXPECT_EQ(decimals_for(5.0), 0);
}

TEST(ResultSet, FindsItsItems) {
    ResultSet set;
    set.items.push_back(unmeasured_item(row(ItemId::K)));
    EXPECT_NE(set.find(ItemId::K), nullptr);
    EXPECT_EQ(set.find(ItemId::E), nullptr);
    EXPECT_THROW((void)set.at(ItemId::E), std::out_of_range);
}

}  // namespace
}  // namespace gyrocal::results
