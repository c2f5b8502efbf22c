#pragma once
// The Appendix B item catalogue: one table that every layer reads (issue 23.1). Each row is one
// calibration item: its id and symbol, its names in Chinese and English (the specification's
// clause 5 terms, the only names any output prints), its clause, unit and display rule, the
// readings that feed it (SPEC Decision "Which readings feed which item"), its uncertainty model
// and its decision rule. The compiler checks a procedure against `feeds`, the analysis selects
// readings by it, and every renderer takes names, units and digits from it.
//
// Supplementary items (outside the specification, e.g. an Allan deviation) are rows too: a
// Catalogue value is copied and extended with `with()`, and handed to the analysis beside the
// item's formula (analysis::SupplementaryItem), so no renderer changes for a new row.
//
// Pure data, no I/O; the rows of the seven clause 5 items are constant for the program's life.

#include <compare>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gyrocal::results {

// What one reading reads (docs/metrology.md "Raw data CSV", raw.csv's `item` column): K (7.1 counts),
// Bs (7.3 gyro at rest), E (7.4–7.7 gyro and table at a calibration point). The one reading
// type of the project: engine::Item and analysis::Item are aliases of it.
enum class ReadingKind { K, Bs, E };
std::string_view to_string(ReadingKind kind);  // "K", "Bs", "E"

// The id of a catalogue item: its symbol as procedure files (`analysis.items`) and
// results.json spell it. The seven clause 5 items are constants (ItemId::K …); a supplementary
// item names its own (a string literal, which outlives every use).
class ItemId {
  public:
    constexpr ItemId() = default;
    constexpr explicit ItemId(std::string_view symbol) : symbol_(symbol) {}
    constexpr std::string_view symbol() const { return symbol_; }
    friend constexpr bool operator==(const ItemId&, const ItemId&) = default;
    friend constexpr auto operator<=>(const ItemId& a, const ItemId& b) {
        return a.symbol_.compare(b.symbol_) <=> 0;
    }

    static const ItemId K;   // 5.1 / 7.1
    static const ItemId Kl;  // 5.2 / 7.2
    static const ItemId Bs;  // 5.3 / 7.3
    static const ItemId E;   // 5.4 / 7.4
    static const ItemId R;   // 5.5 / 7.5
    static const ItemId Cv;  // 5.6 / 7.6
    static const ItemId Cg;  // 5.7 / 7.7

  private:
    std::string_view symbol_;
};
inline constexpr ItemId ItemId::K{"K"};
inline constexpr ItemId ItemId::Kl{"Kl"};
inline constexpr ItemId ItemId::Bs{"Bs"};
inline constexpr ItemId ItemId::E{"E"};
inline constexpr ItemId ItemId::R{"R"};
inline constexpr ItemId ItemId::Cv{"Cv"};
inline constexpr ItemId ItemId::Cg{"Cg"};
inline std::string_view to_string(ItemId id) {
    return id.symbol();
}

// Which readings of a plan or a raw.csv feed an item, as the compiler counts them (SPEC
// Decision "Which readings feed which item"; the reference is 60 °/s pointing up, 7.6/7.7).
enum class Selection {
    k_runs,             // K readings; `minimum` distinct angles θᵢ (7.1, 7.2)
    bs_readings,        // Bs readings; `minimum` of them (7.3)
    reference_first,    // E, first repeat at the reference rate and pointing (7.4)
    reference_repeats,  // E, every repeat at the reference; `minimum` repeats (7.5)
    other_rates,      // E, first repeat at each rate ≠ reference, pointing up, + reference (7.6)
    other_pointings,  // E, first repeat at each pointing ≠ up, at 60 °/s, + reference (7.7)
    none,             // a supplementary item whose formula chooses its own readings
};

struct Feed {
    Selection selection = Selection::none;
    ReadingKind reading = ReadingKind::E;
    std::size_t minimum = 1;  // of angles, readings, repeats or compared conditions
    // What the compiler says a procedure lacks: "K readings at two or more angles (7.2)".
    std::string_view needs;
    // SPEC's Decision in a sentence, for README, the certificate's method notes and --help.
    std::string_view text;
};

// How the value of an item is written (issue 23.2): with an uncertainty, to the last digit of
// U (U itself rounded up to two significant digits, JJF 1059.1 §5.3.8); without one, to
// `significant` significant digits. Always fixed-point, never e-notation.
struct DisplayRule {
    int significant = 3;      // digits without an uncertainty
    bool plus_minus = false;  // E is a bound on |Eᵢ|: "±0.27″"
};

struct ItemDefinition {
    ItemId id;
    std::string_view name_zh;  // clause 5: 标度因数线性度
    std::string_view name_en;  // SPEC Appendix B: scale-factor linearity
    std::string_view clause;   // "5.2, 7.2"
    std::string_view unit;     // as printed: "counts/°", "%", "°/h", "″"
    std::string_view
        unit_ascii;  // as results.json has always spelt it: "counts/deg", "deg/h", "arcsec"
    DisplayRule display;
    Feed feeds;
    std::string_view formula;            // "Kl = (max Kᵢ − min Kᵢ)/K × 100 %"
    std::string_view uncertainty_model;  // what U covers, one sentence (clause 8)
    std::string_view decision_rule;      // how conformity is judged, where a limit is given
    bool supplementary = false;          // outside the specification (SPEC Decision)

    std::string_view symbol() const { return id.symbol(); }
};

// An ordered set of rows: the seven clause 5 items in Appendix B order, then supplementary
// rows in the order added. Values are cheap to copy (rows hold views of string literals).
class Catalogue {
  public:
    // The seven items of clause 5, in Appendix B's order.
    static const Catalogue& appendix_b();

    // This catalogue plus one row. Throws std::invalid_argument for an id already present or
    // an empty one.
    Catalogue with(ItemDefinition row) const;

    std::span<const ItemDefinition> items() const { return rows_; }
    // The row of `id`, or nullptr.
    const ItemDefinition* find(ItemId id) const;
    // The row of `id`; throws std::out_of_range naming it when absent.
    const ItemDefinition& at(ItemId id) const;
    // The row whose symbol is `symbol` (as a procedure file spells it), or nullptr.
    const ItemDefinition* find(std::string_view symbol) const;
    // "K, Kl, Bs, E, R, Cv, Cg": for messages listing the known items.
    std::string symbols() const;

  private:
    std::vector<ItemDefinition> rows_;
};

}  // namespace gyrocal::results
