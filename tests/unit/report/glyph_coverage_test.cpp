// The certificate's fonts' coverage, warned about at `start` (issue 30.5), against the fonts
// fontconfig finds here (fonts-dejavu-core and fonts-noto-cjk, scripts/test installs both).

#include "gyrocal/report/glyph_coverage.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace gyrocal::report {
namespace {

TEST(GlyphCoverage, LatinAndChineseNamesAreDrawable) {
    EXPECT_TRUE(undrawable_characters("Li Wei, Müller & Søn").empty());
    EXPECT_TRUE(undrawable_characters("北京长城计量测试技术研究所　陀螺仪").empty());
}

TEST(GlyphCoverage, ScriptsNeitherFaceHoldsAreNamedOnceInOrder) {
    // U+12000 CUNEIFORM SIGN A and U+E000 (private use) are in neither DejaVu Sans nor Noto
    // Sans CJK; the second cuneiform sign is not named twice.
    const auto codes = undrawable_characters("SN-\xf0\x92\x80\x80-\xee\x80\x80-\xf0\x92\x80\x80");
    EXPECT_EQ(codes, (std::vector<char32_t>{0x12000, 0xE000}));
    EXPECT_EQ(code_point_list(codes), "U+12000, U+E000");
}

}  // namespace
}  // namespace gyrocal::report
