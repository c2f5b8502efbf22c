#include "gyrocal/results/result_set.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "gyrocal/metrology/rounding.hpp"

namespace gyrocal::results {

namespace {

bool zh(Language l) {
    return l == Language::zh;
}

// The quantum of the last of `significant` digits of v: (2768.0123, 7) → 0.001.
double significant_quantum(double v, int significant) {
    if (!(std::abs(v) > 0.0) || !std::isfinite(v)) {
        return std::pow(10.0, -(significant - 1));
    }
    const double exponent = std::floor(std::log10(std::abs(v)));
    return std::pow(10.0, exponent - (significant - 1));
}

// A figure with up to three significant digits and no trailing zeros, never in e-notation:
// k = 2 → "2", 2.2281 → "2.23", p = 95 → "95".
std::string short_text(double v) {
    const int decimals = std::max(0, decimals_for(significant_quantum(v, 3)));
    std::string s = fixed_text(v, decimals);
    if (s.find('.') != std::string::npos) {
        while (s.back() == '0') {
            s.pop_back();
        }
        if (s.back() == '.') {
            s.pop_back();
        }
    }
    return s;
}

// "0.27″" and "12°" take no space before the unit; "%", "°/h" and "counts/°" take one
// (GB 3101's rule for the degree, minute and second signs).
std::string with_unit(const std::string& number, std::string_view unit) {
    if (unit.empty()) {
        return number;
    }
    if (unit == "″" || unit == "°" || unit == "′") {
        return number + std::string{unit};
    }
    return number + " " + std::string{unit};
}

}  // namespace

int decimals_for(double quantum) {
    if (!(quantum > 0.0) || quantum >= 1.0) {
        return 0;
    }
    return static_cast<int>(std::lround(-std::log10(quantum)));
}

std::string fixed_text(double v, int decimals) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", std::max(0, decimals), v);
    std::string s = buf;
    // A value that rounds to zero is written without its sign.
    if (s.front() == '-' && s.find_first_not_of("-0.") == std::string::npos) {
        s.erase(0, 1);
    }
    return s;
}

ItemResult unmeasured_item(const ItemDefinition& row) {
    ItemResult item;
    item.definition = row;
    return item;
}

ItemResult unresolved_item(const ItemDefinition& row) {
    ItemResult item = unmeasured_item(row);
    item.unresolved = true;
    return item;
}

ItemResult make_item(const ItemDefinition& row, const Measured& m) {
    ItemResult item;
    item.definition = row;
    item.value = m.value;
    if (m.u && std::isfinite(*m.u) && *m.u >= 0.0) {
        ItemUncertainty u;
        u.standard = *m.u;
        u.k = m.k;
        u.unrounded = m.k * *m.u;
        // JJF 1059.1 §5.3.8: U to at most two significant digits, rounded up.
        u.expanded = metrology::round_up_significant(u.unrounded, 2);
        u.probability = m.probability;
        u.nu_eff = m.nu_eff;
        u.model = m.model.empty() ? std::string{row.uncertainty_model} : m.model;
        item.uncertainty = u;
    }
    if (item.uncertainty && item.uncertainty->expanded > 0.0) {
        // The result to U's last digit (JJF 1059.1 §5.3.8).
        item.quantum = metrology::last_digit_quantum(item.uncertainty->expanded, 2);
        item.below_u = std::abs(m.value) < item.uncertainty->expanded;
    } else {
        item.quantum = significant_quantum(m.value, row.display.significant);
    }
    item.decimals = decimals_for(item.quantum);
    return item;
}

std::string value_text(const ItemResult& item, Language language) {
    if (!item.value) {
        if (item.unresolved) {
            return zh(language) ? "未分辨" : "not resolved";
        }
        return zh(language) ? "未测量" : "not measured";
    }
    const std::string number =
        (item.definition.display.plus_minus ? "±" : "") + fixed_text(*item.value, item.decimals);
    return with_unit(number, item.definition.unit);
}

std::string uncertainty_text(const ItemResult& item, Language language) {
    if (!item.uncertainty) {
        return zh(language) ? "U 未评定" : "U not evaluated";
    }
    const ItemUncertainty& u = *item.uncertainty;
    // U is printed with its own two digits, which are never finer than the value's.
    const int decimals =
        u.expanded > 0.0 ? decimals_for(metrology::last_digit_quantum(u.expanded, 2)) : 0;
    std::string s = "U = " + with_unit(fixed_text(u.expanded, decimals), item.definition.unit);
    if (u.source == UncertaintySource::monte_carlo) {
        // JCGM 101 7.7: a coverage interval from the propagated distribution has no k.
        s += ", p = " + short_text(u.probability.value_or(0.95) * 100.0) + " %, " +
             (zh(language) ? "蒙特卡洛法" : "Monte Carlo");
        return s;
    }
    s += ", k = " + short_text(u.k);
    if (u.probability) {
        s += ", p = " + short_text(*u.probability * 100.0) + " %";
    }
    if (u.nu_eff && std::isfinite(*u.nu_eff)) {
        s += ", ν_eff = " + fixed_text(*u.nu_eff, 1);
    }
    return s;
}

std::string statement(const ItemResult& item, Language language) {
    if (!item.value) {
        return value_text(item, language);
    }
    return value_text(item, language) + " (" + uncertainty_text(item, language) + ")";
}

std::string name_text(const ItemDefinition& row, Language language) {
    return std::string{zh(language) ? row.name_zh : row.name_en} + " " +
           std::string{row.id.symbol()};
}

std::string below_u_remark(const ItemResult& item, Language language) {
    return item.below_u ? below_u_note(language) : std::string{};
}

std::string below_u_note(Language language) {
    return zh(language) ? "低于其扩展不确定度，与零无法区分"
                        : "below its expanded uncertainty: not distinguishable from zero";
}

const ItemResult* ResultSet::find(ItemId id) const {
    const auto it =
        std::find_if(items.begin(), items.end(), [&](const ItemResult& i) { return i.id() == id; });
    return it == items.end() ? nullptr : &*it;
}

const ItemResult& ResultSet::at(ItemId id) const {
    const ItemResult* item = find(id);
    if (item == nullptr) {
        throw std::out_of_range("no result for item " + std::string{id.symbol()});
    }
    return *item;
}

}  // namespace gyrocal::results
