// Issue 27: the Allan-deviation noise terms as supplementary catalogue rows (allan_items.hpp).

#include "gyrocal/results/allan_items.hpp"

namespace gyrocal::results {

namespace {

constexpr std::string_view kClause = "supplementary (IEEE Std 952 Annex C)";
constexpr std::string_view kModel =
    "standard uncertainty of the slope-method fit (each σ(τ) weighted by its EDF, scaled up by "
    "the scatter about the line), k = 2";

ItemDefinition row(ItemId id, std::string_view zh, std::string_view en, std::string_view unit,
                   std::string_view ascii, std::string_view formula) {
    ItemDefinition d;
    d.id = id;
    d.name_zh = zh;
    d.name_en = en;
    d.clause = kClause;
    d.unit = unit;
    d.unit_ascii = ascii;
    d.display = DisplayRule{3, false};
    d.feeds = Feed{Selection::none, ReadingKind::Bs, 0, "a static record (static.csv)",
                   "the static record: the gyro's counts at rest at the DAQ's rate"};
    d.formula = formula;
    d.uncertainty_model = kModel;
    d.decision_rule = "none: outside the specification, no limit";
    d.supplementary = true;
    return d;
}

}  // namespace

const std::array<ItemDefinition, 5>& allan_rows() {
    static const std::array<ItemDefinition, 5> rows = {
        row(kAdevQ, "量化噪声（阿伦方差）", "quantization noise (Allan deviation)", "″", "arcsec",
            "σ(τ) = √3·Q/τ on the −1 line, read at τ = √3 h"),
        row(kAdevN, "角度随机游走（阿伦方差）", "angle random walk (Allan deviation)", "°/√h",
            "deg/sqrt(h)", "σ(τ) = N/√τ on the −1/2 line, read at τ = 1 h"),
        row(kAdevB, "零偏不稳定性（阿伦方差）", "bias instability (Allan deviation)", "°/h",
            "deg/h", "B = flat minimum of σ(τ) / √(2 ln2/π) (0.664)"),
        row(kAdevK, "速率随机游走（阿伦方差）", "rate random walk (Allan deviation)", "°/h/√h",
            "deg/h/sqrt(h)", "σ(τ) = K·√(τ/3) on the +1/2 line, read at τ = 3 h"),
        row(kAdevR, "速率斜坡（阿伦方差）", "rate ramp (Allan deviation)", "°/h²", "deg/h^2",
            "σ(τ) = R·τ/√2 on the +1 line, read at τ = √2 h"),
    };
    return rows;
}

}  // namespace gyrocal::results
