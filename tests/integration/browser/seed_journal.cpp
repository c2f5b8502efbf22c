// The past sessions for dashboard_test.py (issue 25 "What it must show": a session found by its
// instrument serial among 200): made by the journal's own API, before gyrocald opens the file.
//
//   gyrocal_seed_journal JOURNAL N
//
// Session n (0 … N-1) is "past-%03d", finished, instrument serial PAST-%03d, customer "Acme
// Optics" (even n) or "Borealis" (odd), created 2025-12-01T08:MM:SSZ with n seconds added, so
// the newest is the last one.
#include <cstdio>
#include <iostream>
#include <string>

#include "gyrocal/journal/journal.hpp"

int main(int argc, char** argv) {
    if (argc != 3) {
        std::cerr << "usage: gyrocal_seed_journal JOURNAL N\n";
        return 2;
    }
    auto journal = gyrocal::journal::Journal::open(argv[1]);
    if (!journal) {
        std::cerr << journal.error().describe() << "\n";
        return 1;
    }
    const int n = std::stoi(argv[2]);
    for (int i = 0; i < n; ++i) {
        char id[32];
        char serial[32];
        char created[32];
        std::snprintf(id, sizeof id, "past-%03d", i);
        std::snprintf(serial, sizeof serial, "PAST-%03d", i);
        std::snprintf(created, sizeof created, "2025-12-01T08:%02d:%02dZ", i / 60, i % 60);
        gyrocal::journal::SessionRecord r;
        r.id = id;
        r.state = gyrocal::journal::SessionState::finished;
        r.station_file = "stations/bench-a.yaml";
        r.station_sha256 = std::string(64, 'a');
        r.station_snapshot = "station: bench-a\n";
        r.procedure_file = "procedures/past.yaml";
        r.procedure_sha256 = std::string(64, 'b');
        r.procedure_snapshot = "procedure: past\n";
        r.instrument_model = "GG-100";
        r.instrument_serial = serial;
        r.customer_name = i % 2 == 0 ? "Acme Optics" : "Borealis";
        r.operator_name = "ada";
        r.created_at = created;
        r.updated_at = created;
        if (auto made = journal.value().create_session(r); !made) {
            std::cerr << made.error().describe() << "\n";
            return 1;
        }
    }
    return 0;
}
