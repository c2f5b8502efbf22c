// `gyrocal records ...` (records_command.hpp): options, then one call of the registers.
#include "records_command.hpp"

#include <cctype>
#include <ostream>

#include "atomic_file.hpp"
#include "commands.hpp"
#include "gyrocal/api/diagnostic.hpp"
#include "gyrocal/archive/config.hpp"
#include "gyrocal/cli/cli.hpp"
#include "gyrocal/records/registers.hpp"
#include "gyrocal/records/render.hpp"

namespace gyrocal::cli {

namespace {

bool is_date(const std::string& s) {
    if (s.size() != 10 || s[4] != '-' || s[7] != '-') {
        return false;
    }
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (i != 4 && i != 7 && std::isdigit(static_cast<unsigned char>(s[i])) == 0) {
            return false;
        }
    }
    return true;
}

const CLI::Validator kDate{
    [](std::string& value) {
        return is_date(value) ? std::string{} : "expected a date YYYY-MM-DD, got '" + value + "'";
    },
    "", "YYYY-MM-DD"};

std::unique_ptr<records::Registers> open(const RecordsArgs& a, std::ostream& err) {
    std::string conninfo;
    switch (records::database_source(a.database, !a.config.empty())) {
        case records::DatabaseSource::given:
            conninfo = a.database;
            break;
        case records::DatabaseSource::pgservice:
            break;  // "": libpq reads PGSERVICE itself
        case records::DatabaseSource::archive_config:
            try {
                // gyrocal-archive's own parser: the file is read one way, whoever reads it.
                conninfo = archive::load_archive_config(
                               a.config.empty() ? "/etc/gyrocal/archive.yaml" : a.config)
                               .database;
            } catch (const InputError& e) {
                err << "gyrocal records: " << e.what() << "\n";
                return nullptr;
            }
            break;
    }
    records::RecordsError error;
    auto registers = records::Registers::open(conninfo, error);
    if (!registers) {
        err << "gyrocal records: " << error.message << "\n";
    }
    return registers;
}

int failed(std::ostream& err, const records::RecordsError& error) {
    err << "gyrocal records: " << error.message << "\n";
    return kExitFailure;
}

int certificates(const RecordsArgs& a, std::ostream& out, std::ostream& err) {
    if (a.version != 0 && a.write_pdf.empty() && a.write_dcc.empty()) {
        return usage_error(err, "records certificates",
                           "--version needs --write-pdf or --write-dcc");
    }
    auto registers = open(a, err);
    if (!registers) {
        return kExitFailure;
    }
    records::RecordsError error;
    const records::CertificateFilter filter{a.number, a.serial, a.customer,
                                            a.since,  a.until,  a.station};
    const auto rows = registers->certificates(filter, error);
    if (!rows) {
        return failed(err, error);
    }
    if (a.write_pdf.empty() && a.write_dcc.empty()) {
        out << (a.json ? records::json_of(*rows) : records::table_of(*rows));
        return kExitOk;
    }
    // The documents of one certificate: the filters must find exactly one.
    if (rows->size() != 1) {
        err << "gyrocal records certificates: --write-pdf and --write-dcc need the filters to "
               "find one certificate; they find "
            << rows->size() << "\n";
        return kExitFailure;
    }
    const std::string& number = rows->front().number;
    for (const auto& [file, xml] : {std::pair{a.write_pdf, false}, std::pair{a.write_dcc, true}}) {
        if (file.empty()) {
            continue;
        }
        const auto bytes =
            registers->document(rows->front().station, number, a.version, xml, error);
        if (!bytes) {
            return failed(err, error);
        }
        if (!write_atomically(file, *bytes, err)) {
            return kExitFailure;
        }
        out << "wrote " << file << " (" << bytes->size() << " bytes, certificate " << number
            << (a.version != 0 ? ", version " + std::to_string(a.version) : std::string{}) << ")\n";
    }
    return kExitOk;
}

int instrument(const RecordsArgs& a, std::ostream& out, std::ostream& err) {
    auto registers = open(a, err);
    if (!registers) {
        return kExitFailure;
    }
    records::RecordsError error;
    const auto rows = registers->instrument(a.subject, error);
    if (!rows) {
        return failed(err, error);
    }
    if (!a.plot.empty()) {
        std::string why;
        if (!records::plot_history(a.subject, *rows, a.plot, why)) {
            err << "gyrocal records instrument: " << why << "\n";
            return kExitFailure;
        }
    }
    out << (a.json ? records::json_of(a.subject, *rows) : records::table_of(*rows));
    return kExitOk;
}

int standards(const RecordsArgs& a, std::ostream& out, std::ostream& err) {
    auto registers = open(a, err);
    if (!registers) {
        return kExitFailure;
    }
    records::RecordsError error;
    const auto rows = registers->standards(a.due_before, error);
    if (!rows) {
        return failed(err, error);
    }
    out << (a.json ? records::json_of(*rows) : records::table_of(*rows));
    return kExitOk;
}

int used_by(const RecordsArgs& a, std::ostream& out, std::ostream& err) {
    auto registers = open(a, err);
    if (!registers) {
        return kExitFailure;
    }
    records::RecordsError error;
    const auto rows = registers->used_by(a.subject, a.since, error);
    if (!rows) {
        return failed(err, error);
    }
    out << (a.json ? records::json_of(a.subject, *rows) : records::table_of(*rows));
    return kExitOk;
}

int refused(const RecordsArgs& a, std::ostream& out, std::ostream& err) {
    auto registers = open(a, err);
    if (!registers) {
        return kExitFailure;
    }
    records::RecordsError error;
    const auto rows = registers->refused(error);
    if (!rows) {
        return failed(err, error);
    }
    out << (a.json ? records::json_of(*rows) : records::table_of(*rows));
    return kExitOk;
}

}  // namespace

void records_commands(CLI::App& app, RecordsArgs& a, const char* group,
                      const std::function<void(CLI::App*, RecordsAction)>& add) {
    CLI::App* records = app.add_subcommand(
        "records", "the laboratory's registers across stations, from the PostgreSQL archive");
    records->group(group);
    records->footer(
        "Read-only, from the archive gyrocal-archive fills (gyrocal-records(1)): the database\n"
        "is --database, else $PGSERVICE, else the database: of /etc/gyrocal/archive.yaml.");
    records->require_subcommand(1, 1);
    const auto common = [&a](CLI::App& sub) {
        sub.add_option("--database", a.database, "the archive (a libpq connection string)")
            ->type_name("CONNINFO");
        sub.add_option("--config", a.config, "the archive's YAML, whose database: to use")
            ->type_name("FILE");
        sub.add_flag("--json", a.json, "print the register as JSON");
        sub.footer("");
    };

    CLI::App* certs = records->add_subcommand(
        "certificates", "issued certificates: number, version, state, what replaced what");
    common(*certs);
    certs->add_option("--number", a.number, "the certificate's number")->type_name("N");
    certs->add_option("--serial", a.serial, "the instrument's serial")->type_name("S");
    certs->add_option("--customer", a.customer, "a part of the customer's name")->type_name("C");
    certs->add_option("--since", a.since, "issued on or after")->check(kDate);
    certs->add_option("--until", a.until, "issued on or before")->check(kDate);
    certs->add_option("--station", a.station, "the station's id")->type_name("ID");
    certs->add_option("--write-pdf", a.write_pdf, "write the one certificate found's PDF")
        ->type_name("FILE");
    certs->add_option("--write-dcc", a.write_dcc, "write its DCC (XML)")->type_name("FILE");
    certs->add_option("--version", a.version, "of its version V (1 the first issued)")
        ->check(CLI::PositiveNumber)
        ->type_name("V");
    add(certs, [&a](std::ostream& out, std::ostream& err) { return certificates(a, out, err); });

    CLI::App* inst = records->add_subcommand(
        "instrument", "every calibration of an instrument with K, E, R and their U");
    common(*inst);
    inst->add_option("SERIAL", a.subject, "the instrument's serial")->required();
    inst->add_option("--plot", a.plot, "also draw K and E over time (.pdf or .svg)")
        ->type_name("FILE");
    add(inst, [&a](std::ostream& out, std::ostream& err) { return instrument(a, out, err); });

    CLI::App* stds = records->add_subcommand(
        "standards", "every standard of every station with its due date, soonest first");
    common(*stds);
    stds->add_option("--due-before", a.due_before, "only those due before DATE")->check(kDate);
    add(stds, [&a](std::ostream& out, std::ostream& err) { return standards(a, out, err); });

    CLI::App* used = records->add_subcommand(
        "used-by", "every certificate whose session used a standard (the recall question)");
    common(*used);
    used->add_option("SERIAL", a.subject, "the standard's serial")->required();
    used->add_option("--since", a.since, "issued on or after")->check(kDate);
    add(used, [&a](std::ostream& out, std::ostream& err) { return used_by(a, out, err); });

    CLI::App* refusals =
        records->add_subcommand("refused", "the sessions gyrocal-archive refused to copy, and why");
    common(*refusals);
    add(refusals, [&a](std::ostream& out, std::ostream& err) { return refused(a, out, err); });
}

}  // namespace gyrocal::cli
