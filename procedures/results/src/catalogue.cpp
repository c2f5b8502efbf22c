#include "gyrocal/results/catalogue.hpp"

#include <algorithm>
#include <stdexcept>

namespace gyrocal::results {

std::string_view to_string(ReadingKind kind) {
    switch (kind) {
        case ReadingKind::K:
            return "K";
        case ReadingKind::Bs:
            return "Bs";
        case ReadingKind::E:
            return "E";
    }
    return "?";
}

namespace {

// The uncertainty models of Kl, Bs and R are the metrology library's (issue 23.4); where it
// gave none, the row's text says how it is to be read.
constexpr std::string_view kConsistencyModel =
    "u from the two single readings' repeatability R (√2·R over |M_ref|) and the tilt-coupled "
    "Earth rate over the readings' delays, at the worst point (issue 11.6)";
constexpr std::string_view kMaximumRule =
    "at most the station's maximum (gyro.max_*), ILAC-G8 rule of gyro.decision_rule with the "
    "guard band w = U";

// Clause 5's terms (spec lines 56–63) and SPEC Appendix B's English, in Appendix B order.
std::vector<ItemDefinition> clause5_rows() {
    std::vector<ItemDefinition> rows;
    rows.push_back({ItemId::K,
                    "标度因数",
                    "scale factor",
                    "5.1, 7.1",
                    "counts/°",
                    "counts/deg",
                    {7, false},
                    {Selection::k_runs, ReadingKind::K, 1, "K readings (7.1)",
                     "every K run: Kᵢ = Cᵢ/θᵢ, with θᵢ corrected for the Earth's rotation"},
                    "K = mean of Kᵢ = Cᵢ/θᵢ",
                    "u(K) from the count resolution, u(Cᵢ) = 1/√6 count, over |θᵢ| (issue 11.7)",
                    "none: K is reported, not judged against a limit",
                    false});
    rows.push_back({ItemId::Kl,
                    "标度因数线性度",
                    "scale-factor linearity",
                    "5.2, 7.2",
                    "%",
                    "%",
                    {3, false},
                    {Selection::k_runs, ReadingKind::K, 2, "K readings at two or more angles (7.2)",
                     "the Kᵢ of every K run"},
                    "Kl = (max Kᵢ − min Kᵢ)/K × 100 %",
                    "u(Kl) from the count resolution of the extreme Kᵢ",
                    kMaximumRule,
                    false});
    rows.push_back({ItemId::Bs,
                    "零位漂移",
                    "zero drift",
                    "5.3, 7.3",
                    "°/h",
                    "deg/h",
                    {3, false},
                    {Selection::bs_readings, ReadingKind::Bs, 2, "two or more Bs readings (7.3)",
                     "every Bs reading of the instrument at rest"},
                    "Bs = s(M)/T",
                    "u(Bs) of a standard deviation of n readings, Bs/√(2(n − 1)) (GUM E.4.3)",
                    kMaximumRule,
                    false});
    rows.push_back(
        {ItemId::E,
         "角位置测量偏差",
         "angular position deviation",
         "5.4, 7.4",
         "″",
         "arcsec",
         {3, true},
         {Selection::reference_first, ReadingKind::E, 1, "E readings at 60 deg/s pointing up (7.4)",
          "the first repeat at the reference rate (60 °/s) and pointing (up)"},
         "E = max |Eᵢ|, Eᵢ = Mᵢ − Sᵢ",
         "Appendix A: table positioning, tilt, zero drift, Earth rate and the "
         "repeatability of a single observation",
         "every Eᵢ within ±MPE (gyro.mpe_e_arcsec), ILAC-G8 rule of "
         "gyro.decision_rule with the guard band w = U",
         false});
    rows.push_back({ItemId::R,
                    "角位置测量重复性",
                    "angular position repeatability",
                    "5.5, 7.5",
                    "″",
                    "arcsec",
                    {3, false},
                    {Selection::reference_repeats, ReadingKind::E, 2,
                     "two or more repeats of the E readings at 60 deg/s pointing up (7.5)",
                     "every repeat at the reference rate and pointing"},
                    "R = max Rᵢ, Rᵢ = s(Eᵢ,ⱼ) over the repeats",
                    "u(R) of a standard deviation of n repeats, R/√(2(n − 1)) (GUM E.4.3)",
                    kMaximumRule,
                    false});
    rows.push_back({ItemId::Cv,
                    "速率一致性",
                    "rate consistency",
                    "5.6, 7.6",
                    "%",
                    "%",
                    {3, false},
                    {Selection::other_rates, ReadingKind::E, 1,
                     "E readings pointing up at 60 deg/s (the reference) and at other rates (7.6)",
                     "the first repeat at each rate against the first at 60 °/s, all pointing up"},
                    "Cv = max |Mᵢ,v − Mᵢ,ref|/|Mᵢ,ref| × 100 %",
                    kConsistencyModel,
                    kMaximumRule,
                    false});
    rows.push_back({ItemId::Cg,
                    "指向一致性",
                    "pointing consistency",
                    "5.7, 7.7",
                    "%",
                    "%",
                    {3, false},
                    {Selection::other_pointings, ReadingKind::E, 1,
                     "E readings at 60 deg/s pointing up (the reference) and at other pointings "
                     "(7.7)",
                     "the first repeat at each pointing against the first pointing up, all at "
                     "60 °/s"},
                    "Cg = max |Mᵢ,p − Mᵢ,up|/|Mᵢ,up| × 100 %",
                    kConsistencyModel,
                    kMaximumRule,
                    false});
    return rows;
}

}  // namespace

const Catalogue& Catalogue::appendix_b() {
    static const Catalogue kCatalogue = [] {
        Catalogue c;
        c.rows_ = clause5_rows();
        return c;
    }();
    return kCatalogue;
}

Catalogue Catalogue::with(ItemDefinition row) const {
    if (row.id.symbol().empty()) {
        throw std::invalid_argument("a catalogue row needs an id");
    }
    if (find(row.id) != nullptr) {
        throw std::invalid_argument("the catalogue already has an item " +
                                    std::string{row.id.symbol()});
    }
    Catalogue c = *this;
    c.rows_.push_back(row);
    return c;
}

const ItemDefinition* Catalogue::find(ItemId id) const {
    const auto it = std::find_if(rows_.begin(), rows_.end(),
                                 [&](const ItemDefinition& r) { return r.id == id; });
    return it == rows_.end() ? nullptr : &*it;
}

const ItemDefinition& Catalogue::at(ItemId id) const {
    const ItemDefinition* row = find(id);
    if (row == nullptr) {
        throw std::out_of_range("no catalogue item " + std::string{id.symbol()});
    }
    return *row;
}

const ItemDefinition* Catalogue::find(std::string_view symbol) const {
    return find(ItemId{symbol});
}

std::string Catalogue::symbols() const {
    std::string s;
    for (const auto& r : rows_) {
        s += (s.empty() ? "" : ", ") + std::string{r.id.symbol()};
    }
    return s;
}

}  // namespace gyrocal::results
