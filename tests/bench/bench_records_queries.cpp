// The registers' query times (issue 26 item 4; docs/records.md "Scale"): each register of
// records/registers asked `runs` times over one connection, with the arguments varied the way a
// quality manager varies them (a different serial, number, standard each time), and its p50,
// p99 and maximum printed (target p99 <= 100 ms). bench_records loads the archive first.
//
// usage: bench_records_queries CONNINFO RUNS SERIALS STANDARDS NUMBERS
//   SERIALS, STANDARDS, NUMBERS: comma-separated values to ask about in turn.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "gyrocal/records/registers.hpp"

namespace {

std::vector<std::string> split(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        out.push_back(item);
    }
    return out;
}

const std::string& pick(const std::vector<std::string>& v, int i) {
    return v[static_cast<std::size_t>(i) % v.size()];
}

double quantile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    const auto i = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
    return v[std::min(i, v.size() - 1)];
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 6) {
        std::fprintf(stderr,
                     "usage: bench_records_queries CONNINFO RUNS SERIALS STANDARDS NUMBERS\n");
        return 2;
    }
    const int runs = std::atoi(argv[2]);
    const auto serials = split(argv[3]);
    const auto standards = split(argv[4]);
    const auto numbers = split(argv[5]);
    if (runs < 1 || serials.empty() || standards.empty() || numbers.empty()) {
        std::fprintf(stderr, "bench_records_queries: nothing to ask\n");
        return 2;
    }
    gyrocal::records::RecordsError error;
    auto registers = gyrocal::records::Registers::open(argv[1], error);
    if (!registers) {
        std::fprintf(stderr, "bench_records_queries: %s\n", error.message.c_str());
        return 1;
    }
    std::size_t rows = 0;
    bool ok = true;
    const auto check = [&](bool answered) {
        if (!answered) {
            std::fprintf(stderr, "bench_records_queries: %s\n", error.message.c_str());
            ok = false;
        }
    };
    using Ask = std::function<void(int)>;
    const std::vector<std::pair<std::string, Ask>> asks{
        {"certificates --serial",
         [&](int i) {
             gyrocal::records::CertificateFilter f;
             f.serial = pick(serials, i);
             const auto r = registers->certificates(f, error);
             check(r.has_value());
             rows += r ? r->size() : 0;
         }},
        {"certificates --number",
         [&](int i) {
             gyrocal::records::CertificateFilter f;
             f.number = pick(numbers, i);
             const auto r = registers->certificates(f, error);
             check(r.has_value());
             rows += r ? r->size() : 0;
         }},
        {"certificates --write-pdf",
         [&](int i) {
             const auto r = registers->document("", pick(numbers, i), 0, false, error);
             check(r.has_value());
             rows += r ? std::size_t{1} : std::size_t{0};
         }},
        {"instrument",
         [&](int i) {
             const auto r = registers->instrument(pick(serials, i), error);
             check(r.has_value());
             rows += r ? r->size() : 0;
         }},
        {"standards",
         [&](int) {
             const auto r = registers->standards("", error);
             check(r.has_value());
             rows += r ? r->size() : 0;
         }},
        {"standards --due-before",
         [&](int) {
             const auto r = registers->standards("2027-01-01", error);
             check(r.has_value());
             rows += r ? r->size() : 0;
         }},
        {"used-by",
         [&](int i) {
             const auto r = registers->used_by(pick(standards, i), "", error);
             check(r.has_value());
             rows += r ? r->size() : 0;
         }},
    };
    std::printf("%-26s %6s %9s %9s %9s %8s\n", "register", "runs", "p50 ms", "p99 ms", "max ms",
                "rows/run");
    double worst = 0.0;
    for (const auto& [name, ask] : asks) {
        std::vector<double> ms;
        rows = 0;
        ask(0);  // one warm-up: the first plan and the first pages read
        rows = 0;
        for (int i = 0; i < runs; ++i) {
            const auto t0 = std::chrono::steady_clock::now();
            ask(i);
            ms.push_back(
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count());
        }
        const double p99 = quantile(ms, 0.99);
        worst = std::max(worst, p99);
        std::printf("%-26s %6d %9.2f %9.2f %9.2f %8.1f\n", name.c_str(), runs, quantile(ms, 0.5),
                    p99, *std::max_element(ms.begin(), ms.end()), static_cast<double>(rows) / runs);
    }
    std::printf("worst p99: %.2f ms (target <= 100 ms): %s\n", worst,
                worst <= 100.0 ? "met" : "NOT MET");
    return ok ? 0 : 1;
}
