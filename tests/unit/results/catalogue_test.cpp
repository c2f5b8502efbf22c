// The Appendix B catalogue: the seven clause 5 items in order, with the specification's own
// terms (spec clause 5, "计量特性", 5.1–5.7; English from SPEC Appendix B), and rows a
// supplementary item adds.

#include "gyrocal/results/catalogue.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace gyrocal::results {
namespace {

TEST(Catalogue, TheSevenClause5ItemsInAppendixBOrderWithTheSpecsTerms) {
    // Copied from the specification's clause 5 (5.1 标度因数（符号：K） … 5.7 指向一致性（符号：
    // Cg）) and SPEC.md's Appendix B table, not from the catalogue.
    struct Expected {
        const char* symbol;
        const char* zh;
        const char* en;
    };
    const std::vector<Expected> expected = {
        {"K", "标度因数", "scale factor"},
        {"Kl", "标度因数线性度", "scale-factor linearity"},
        {"Bs", "零位漂移", "zero drift"},
        {"E", "角位置测量偏差", "angular position deviation"},
        {"R", "角位置测量重复性", "angular position repeatability"},
        {"Cv", "速率一致性", "rate consistency"},
        {"Cg", "指向一致性", "pointing consistency"},
    };
    const auto items = Catalogue::appendix_b().items();
    ASSERT_EQ(items.size(), expected.size());
    for (std::size_t i = 0; i < items.size(); ++i) {
        SCOPED_TRACE(expected[i].symbol);
        EXPECT_EQ(items[i].symbol(), expected[i].symbol);
        EXPECT_EQ(items[i].name_zh, expected[i].zh);
        EXPECT_EQ(items[i].name_en, expected[i].en);
        EXPECT_FALSE(items[i].supplementary);
        EXPECT_FALSE(items[i].feeds.needs.empty());
        EXPECT_FALSE(items[i].uncertainty_model.empty());
        EXPECT_FALSE(items[i].decision_rule.empty());
        // Clause 5.(i+1) and clause 7.(i+1).
        EXPECT_EQ(items[i].clause, "5." + std::to_string(i + 1) + ", 7." + std::to_string(i + 1));
    }
    EXPECT_EQ(Catalogue::appendix_b().symbols(), "K, Kl, Bs, E, R, Cv, Cg");
}

TEST(Catalogue, FeedsFollowTheDecisionWhichReadingsFeedWhichItem) {
    const Catalogue& c = Catalogue::appendix_b();
    EXPECT_EQ(c.at(ItemId::K).feeds.selection, Selection::k_runs);
    EXPECT_EQ(c.at(ItemId::K).feeds.minimum, 1U);
    EXPECT_EQ(c.at(ItemId::Kl).feeds.selection, Selection::k_runs);
    EXPECT_EQ(c.at(ItemId::Kl).feeds.minimum, 2U);  // max Kᵢ − min Kᵢ needs two angles
    EXPECT_EQ(c.at(ItemId::Bs).feeds.reading, ReadingKind::Bs);
    EXPECT_EQ(c.at(ItemId::Bs).feeds.minimum, 2U);  // a standard deviation needs two
    EXPECT_EQ(c.at(ItemId::E).feeds.selection, Selection::reference_first);
    EXPECT_EQ(c.at(ItemId::R).feeds.selection, Selection::reference_repeats);
    EXPECT_EQ(c.at(ItemId::R).feeds.minimum, 2U);
    EXPECT_EQ(c.at(ItemId::Cv).feeds.selection, Selection::other_rates);
    EXPECT_EQ(c.at(ItemId::Cg).feeds.selection, Selection::other_pointings);
    EXPECT_TRUE(c.at(ItemId::E).display.plus_minus);
    EXPECT_EQ(c.at(ItemId::K).unit_ascii, "counts/deg");
    EXPECT_EQ(c.at(ItemId::R).unit, "″");
}

TEST(Catalogue, ASupplementaryRowExtendsACopy) {
    ItemDefinition adev;
    adev.id = ItemId{"ADEV"};
    adev.name_zh = "阿伦偏差";
    adev.name_en = "Allan deviation";
    adev.unit = "°/h";
    adev.supplementary = true;
    const Catalogue extended = Catalogue::appendix_b().with(adev);
    ASSERT_EQ(extended.items().size(), 8U);
    EXPECT_EQ(extended.items().back().symbol(), "ADEV");
    ASSERT_NE(extended.find("ADEV"), nullptr);
    EXPECT_TRUE(extended.find("ADEV")->supplementary);
    // The shared table is not changed.
    EXPECT_EQ(Catalogue::appendix_b().items().size(), 7U);
    EXPECT_EQ(Catalogue::appendix_b().find("ADEV"), nullptr);
    EXPECT_THROW((void)extended.with(adev), std::invalid_argument);
    EXPECT_THROW((void)Catalogue::appendix_b().with(ItemDefinition{}), std::invalid_argument);
    EXPECT_THROW((void)Catalogue::appendix_b().at(ItemId{"nope"}), std::out_of_range);
}

TEST(Catalogue, ReadingKindsSpellRawCsvsItemColumn) {
    EXPECT_EQ(to_string(ReadingKind::K), "K");
    EXPECT_EQ(to_string(ReadingKind::Bs), "Bs");
    EXPECT_EQ(to_string(ReadingKind::E), "E");
}

}  // namespace
}  // namespace gyrocal::results
