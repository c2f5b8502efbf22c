#pragma once
// One result value behind every output (issue 23.1/23.2): per catalogue item its value, its
// uncertainty (U with k, or the Monte Carlo's coverage interval and its probability), unit,
// resolution, whether it lies below its U, its conformity and flags; the point table of E and
// R. The analysis computes it once (analysis::AnalysisResult::results); results.json, the
// Appendix B table, the PDF, the DCC and the console render it and compute nothing.
//
// `statement()` is the item's text as every output prints it: the value with its U and k, in
// the same digits everywhere, never in e-notation.

#include <optional>
#include <string>
#include <vector>

#include "gyrocal/results/catalogue.hpp"

namespace gyrocal::results {

enum class Language { zh, en };

// Where U comes from.
enum class UncertaintySource {
    gum,          // U = k·u_c (k fixed, or t_p(ν_eff) under Welch–Satterthwaite)
    monte_carlo,  // the Monte Carlo's coverage interval (JCGM 101 7.7); no k
};

struct ItemUncertainty {
    double standard = 0.0;   // u (or u_c), in the item's unit, unrounded
    double unrounded = 0.0;  // U before rounding
    double expanded = 0.0;   // U as reported: rounded up to two significant digits
    UncertaintySource source = UncertaintySource::gum;
    double k = 2.0;  // meaningful for source == gum
    // The coverage probability: Welch's p, or the Monte Carlo's; absent for a fixed k.
    std::optional<double> probability;
    std::optional<double> nu_eff;  // where Welch–Satterthwaite gave it (finite)
    std::string model;             // what U covers, one sentence (from the analysis or the row)
};

// The conformity statement of one item (ILAC-G8), as the analysis judged it.
struct ItemConformity {
    std::string limit;    // "±1″", "≤ 0.01 %"
    std::string rule;     // "guarded_acceptance" / "simple_acceptance"
    std::string verdict;  // "pass" / "fail" / "undecided"
    bool within_limits = false;
    double guard_band = 0.0;
    double probability_of_conformance = 0.0;
};

struct ItemResult {
    ItemDefinition definition;  // the catalogue row (names, unit, display rule)
    // The measured value in the item's unit; absent: not measured (no readings feed it).
    std::optional<double> value;
    // Absent: no uncertainty evaluated (the statement says so; clause 8 asks for one).
    std::optional<ItemUncertainty> uncertainty;
    // The last digit the value is stated to (U's last digit; else from the display rule).
    double quantum = 0.0;
    int decimals = 0;  // digits after the point that show `quantum`
    // The value lies below its U: it cannot be told from zero. Stated like any other value
    // (issue 23.2); outputs may add below_u_remark().
    bool below_u = false;
    // Analysed but not resolved (issue 27): the data were there, but show no stretch of the
    // slope the item is read from (an Allan noise term), so there is no value to state.
    bool unresolved = false;
    std::optional<ItemConformity> conformity;
    std::vector<std::string> flags;  // codes of the analysis's flags that bear on the item

    ItemId id() const { return definition.id; }
};

// One calibration point of 7.4/7.5: Eᵢ of the first repeat and Rᵢ over the repeats.
struct PointResult {
    double nominal_deg = 0.0;
    double e_arcsec = 0.0;
    std::optional<double> r_arcsec;  // absent with a single repeat
    std::size_t repeats = 0;
};

struct ResultFlag {
    std::string code;
    std::string message;
};

struct ResultSet {
    std::vector<ItemResult> items;    // in catalogue order, every row (measured or not)
    std::vector<PointResult> points;  // the 12 Eᵢ with their Rᵢ, by nominal angle
    int point_decimals = 2;           // Eᵢ and Rᵢ are stated to E's resolution
    std::vector<ResultFlag> flags;    // the analysis's flags, in order

    const ItemResult* find(ItemId id) const;
    const ItemResult& at(ItemId id) const;  // std::out_of_range when absent
};

// What an item's formula gives, before rounding: the value and, where known, its standard
// uncertainty and coverage factor. make_item() turns it into an ItemResult by the row's rules.
struct Measured {
    double value = 0.0;
    std::optional<double> u;  // standard uncertainty, the item's unit
    double k = 2.0;
    std::optional<double> probability;
    std::optional<double> nu_eff;
    std::string model;  // empty: the row's uncertainty_model
};

// The ItemResult of `row` for a measured value: U = k·u rounded up to two significant digits
// (JJF 1059.1 §5.3.8), the value's quantum U's last digit, below_u when |value| < U.
ItemResult make_item(const ItemDefinition& row, const Measured& measured);
// The ItemResult of an item that was not measured.
ItemResult unmeasured_item(const ItemDefinition& row);
// The ItemResult of an item analysed but not resolved by its data (an Allan noise term whose
// slope the record does not show): no value, stated "not resolved".
ItemResult unresolved_item(const ItemDefinition& row);

// The value as printed: "0.00056 %", "±0.27″", "2768.012 counts/°" (fixed-point, the item's
// decimals); "未测量" / "not measured" when absent, "未分辨" / "not resolved" when
// analysed but unresolved (the certificate's Allan page says the same).
std::string value_text(const ItemResult& item, Language language);
// U alone: "U = 0.00064 %, k = 2", or "U = 0.30″, p = 95 %, Monte Carlo" (蒙特卡洛法); for a
// missing uncertainty "U 未评定" / "U not evaluated".
std::string uncertainty_text(const ItemResult& item, Language language);
// The item's statement, the same in every output: "0.00056 % (U = 0.00064 %, k = 2)"; a value
// below its U is stated the same way; "not measured" alone when absent.
std::string statement(const ItemResult& item, Language language);
// The item's name: "标度因数线性度 Kl" / "scale-factor linearity Kl".
std::string name_text(const ItemDefinition& row, Language language);
// For a value below its U: "低于其扩展不确定度，与零无法区分" / "below its expanded uncertainty:
// not distinguishable from zero". Empty otherwise.
std::string below_u_remark(const ItemResult& item, Language language);
// The same remark for any item (a table's footnote).
std::string below_u_note(Language language);

// Fixed-point text of v with `decimals` digits; "-0.00" is written "0.00".
std::string fixed_text(double v, int decimals);
// Decimal places that show a value on the grid of `quantum` (0.01 → 2, 5 → 0).
int decimals_for(double quantum);

}  // namespace gyrocal::results
