#pragma once
// The laboratory's registers (issue 26 item 2; docs/records.md): questions about every station
// at once, answered from the PostgreSQL archive that gyrocal-archive fills. Certificates by
// number, serial, customer, date or station, with every version's PDF and DCC; an instrument's
// calibrations with K, E and R and their U; every standard of every station with its due date;
// every certificate whose session used a standard.
//
// Read-only: every query runs in a READ ONLY transaction, and the role it connects as should
// hold SELECT only (gyrocal_reader, docs/records.md "Roles"); only gyrocal-archive writes.
//
// Lifecycle: open() connects and prepares the statements; each query is one read-only
// transaction. Thread: one thread at a time (a libpqxx connection is not shared).

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace gyrocal::records {

// A register's failure (the database unreachable, a query refused): what and why.
struct RecordsError {
    std::string message;
};

// `records certificates`' filters; an empty field does not filter. Dates are YYYY-MM-DD
// (UTC), inclusive.
struct CertificateFilter {
    std::string number;
    std::string serial;    // the instrument's
    std::string customer;  // a substring of the customer's name, case-insensitive
    std::string since;
    std::string until;
    std::string station;  // station.id
};

// One issued certificate. A correction is a new certificate (a new number) that names the one
// it replaces; the certificates so linked are one certificate's versions, 1 the first issued.
struct CertificateRow {
    std::string station;
    std::string session;
    std::string number;
    int version = 1;
    std::string state;        // "current", or "replaced" when a later version names it
    std::string replaces;     // the number this one replaces, or ""
    std::string replaced_by;  // the number that replaces this one, or ""
    std::string correction;   // "", "amendment" or "substitution"
    std::string issued_at;
    std::string signatory;
    std::string instrument_model;
    std::string instrument_serial;
    std::string customer;
};

// A value of Appendix B with its expanded uncertainty, as the archived result value states it.
struct Figure {
    std::optional<double> value;
    std::optional<double> expanded;  // U
};

// One calibration of an instrument: a finished session with a result value.
struct Calibration {
    std::string station;
    std::string session;
    std::string date;    // the calibration's date (results.json session.date)
    std::string number;  // the current certificate's, or "" when none was issued
    Figure k;            // counts/°
    Figure e;            // arcsec
    Figure r;            // arcsec
};

// A standard as the newest session of its station lists it.
struct Standard {
    std::string station;
    std::string role;  // turntable, timer, environment, ...
    std::string serial;
    std::string manufacturer;
    std::string model;
    std::string certificate;  // the standard's own calibration certificate
    std::string calibrated_by;
    std::string due;  // YYYY-MM-DD
};

// A certificate whose session used a standard.
struct Use {
    std::string station;
    std::string session;
    std::string role;
    std::string number;
    std::string issued_at;
    std::string instrument_serial;
    std::string customer;
};

// A session gyrocal-archive refused to copy (its station file states another station than its
// journal's archive.yaml entry), with the reason its log gave; nothing else of it is archived.
struct Refusal {
    std::string station;  // the station archive.yaml names the journal under
    std::string journal;  // the journal's identity
    std::string session;
    std::string journal_path;    // where the archiver read it
    std::string stated_station;  // the station.id its station file states
    std::string reason;
    std::string first_at;  // UTC, YYYY-MM-DDTHH:MM:SSZ
    std::string last_at;
};

class Registers {
  public:
    // Connects (a libpq connection string: "service=gyrocal", "host=... dbname=...", or ""
    // for the environment's PGSERVICE/PGHOST...). A failure says why.
    static std::unique_ptr<Registers> open(const std::string& conninfo, RecordsError& error);
    ~Registers();
    Registers(const Registers&) = delete;
    Registers& operator=(const Registers&) = delete;

    // Ordered by issue time, then number. Nothing and `error` set on a failure.
    std::optional<std::vector<CertificateRow>> certificates(const CertificateFilter& filter,
                                                            RecordsError& error);
    // The PDF (or, with xml, the DCC) of version `version` of the certificate `number` of
    // `station` belongs to (0: `number` itself), byte for byte as it was issued. Each station
    // numbers its own certificates, so a number alone may name two: `station` "" takes the
    // first station's.
    std::optional<std::string> document(const std::string& station, const std::string& number,
                                        int version, bool xml, RecordsError& error);
    // Every calibration of the instrument `serial`, oldest first.
    std::optional<std::vector<Calibration>> instrument(const std::string& serial,
                                                       RecordsError& error);
    // Every standard of every station, by due date, then station and role; with due_before
    // only those due before it.
    std::optional<std::vector<Standard>> standards(const std::string& due_before,
                                                   RecordsError& error);
    // Every certificate whose session used the standard `serial`, issued on or after `since`.
    std::optional<std::vector<Use>> used_by(const std::string& serial, const std::string& since,
                                            RecordsError& error);

    // The sessions the archiver refused, the latest refusal first.
    std::optional<std::vector<Refusal>> refused(RecordsError& error);

    struct Impl;

  private:
    explicit Registers(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// Which database the registers read: --database if given; else, unless a configuration file is
// named (`config_named`), PGSERVICE's (libpq reads it itself); else the archive's YAML
// (/etc/gyrocal/archive.yaml or --config), which only gyrocal-archive's own parser reads
// (archive::load_archive_config: one file, one parser).
enum class DatabaseSource { given, pgservice, archive_config };
DatabaseSource database_source(const std::string& database, bool config_named);

}  // namespace gyrocal::records
