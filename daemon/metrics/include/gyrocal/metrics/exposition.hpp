#pragma once
// A writer of Prometheus' text exposition format 0.0.4 (prometheus.io/docs/instrumenting/
// exposition_formats/, "Text format details"): each family once, its `# HELP` and `# TYPE`
// lines first, then its samples. It holds the project's naming rules (docs/console.md "Metrics"):
// every name starts `gyrocal_` and is lowercase snake case, a counter's name ends `_total`
// and no other's does, a histogram's samples are `_bucket{le}` (cumulative, up to `+Inf`),
// `_sum` and `_count`.
//
// Misuse by the program (a bad or repeated name, a sample before any family, a histogram
// sample in a gauge) throws std::invalid_argument: names are constants of the code, so a test
// finds it. Values from outside (label values, numbers) never throw: label values are escaped
// and made valid UTF-8, numbers of any kind are written as the format spells them. Not
// thread-safe: one writer per rendering.

#include <cstdint>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gyrocal::metrics {

enum class MetricType { counter, gauge, histogram };

// Label name → value, in the order written.
using Labels = std::vector<std::pair<std::string, std::string>>;

// A label value as it goes between the quotes: `\` → `\\`, `"` → `\"`, a newline → `\n`
// (the format's only three escapes); bytes that are not valid UTF-8 become U+FFFD, since a
// scraper refuses the whole page for one invalid label value.
std::string escape_label_value(std::string_view value);
// A HELP text: `\` → `\\`, a newline → `\n`; invalid UTF-8 → U+FFFD.
std::string escape_help(std::string_view text);
// A sample value or an `le` bound: `NaN`, `+Inf`, `-Inf`; an integer of magnitude below 1e15
// without a fraction ("3"); else the shortest decimal that reads back the same double, in
// fixed notation for 1e-5 <= |v| < 1e21 ("0.0005"), scientific otherwise ("1e-07").
std::string format_value(double value);

class ExpositionWriter {
  public:
    // Starts a family: writes its HELP and TYPE. Throws for a name against the rules above or
    // one already written (a histogram's `_bucket`, `_sum` and `_count` count as written).
    void family(std::string_view name, MetricType type, std::string_view help);
    // A counter's or gauge's sample in the current family. A label set already written in the
    // family is skipped (the format allows each series once); returns whether it was written.
    bool sample(const Labels& labels, double value);
    // A histogram's series in the current family: `counts` per bucket (not cumulative), one
    // per bound and a last for above every bound; `upper_bounds` strictly increasing and
    // finite. Writes the cumulative `_bucket` lines, `le="+Inf"` last (= _count), `_sum`, `_count`.
    bool histogram(const Labels& labels, std::span<const double> upper_bounds,
                   std::span<const std::uint64_t> counts, double sum);

    // The page so far.
    const std::string& text() const { return out_; }

  private:
    bool new_series(const Labels& labels);
    void write_sample(std::string_view name, const Labels& labels, const std::string* le,
                      std::string_view value);

    std::string out_;
    std::string name_;  // the current family; empty before the first
    MetricType type_ = MetricType::gauge;
    std::set<std::string> names_;   // every sample name written or reserved
    std::set<std::string> series_;  // the current family's label sets, as written
};

}  // namespace gyrocal::metrics
