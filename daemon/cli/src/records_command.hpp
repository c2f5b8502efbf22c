#pragma once
// `gyrocal records certificates|instrument|standards|used-by` (issue 26 item 2; gyrocal-records(1),
// docs/records.md): the laboratory's registers, read from the PostgreSQL archive, not from a
// daemon. Private to the cli library; libpqxx stays in records/registers.

#include <CLI/CLI.hpp>
#include <functional>
#include <iosfwd>
#include <string>

namespace gyrocal::cli {

struct RecordsArgs {
    std::string database;  // --database: a libpq connection string
    std::string config;    // --config: the archive's YAML (its `database:`)
    bool json = false;
    // certificates
    std::string number, serial, customer, since, until, station;
    std::string write_pdf, write_dcc;
    int version = 0;  // 0: the certificate found itself
    // instrument, used-by
    std::string subject;  // the instrument's or the standard's serial
    std::string plot;
    // standards
    std::string due_before;
};

using RecordsAction = std::function<int(std::ostream& out, std::ostream& err)>;

// Declares `records` and its four commands under `app`; `add` registers each command's action.
void records_commands(CLI::App& app, RecordsArgs& args, const char* group,
                      const std::function<void(CLI::App*, RecordsAction)>& add);

}  // namespace gyrocal::cli
