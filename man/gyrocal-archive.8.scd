gyrocal-archive(8)

# NAME

gyrocal-archive - mirror gyrocal stations' journals into the laboratory's PostgreSQL

# SYNOPSIS

*gyrocal-archive* [*--config* _FILE_] [*--once*] [*-v*]

*gyrocal-archive* [*--config* _FILE_] *--verify* [*--station* _ID_]

*gyrocal-archive* [*--config* _FILE_] *migrate*

*gyrocal-archive* [*--config* _FILE_] *serve* [*--listen* _ADDRESS:PORT_] [*--tokens* _FILE_] [*--database* _CONNINFO_]

*gyrocal-archive* *token create*|*revoke* *--name* _NAME_ [*--tokens* _FILE_]

# DESCRIPTION

*gyrocal-archive* is a client of the stations, not a part of *gyrocald*(8): it follows one or
more stations' SQLite journals, opened for reading only, and copies every session into
PostgreSQL with its snapshots (station file, procedure files, laboratory file), its readings,
runs, flags, events and device statistics, its result value (_results.json_), its draft and
every certificate issued (PDF and DCC bytes, number, and which number each replaces), the
standards its station file states with their own certificates and due dates, and its hash
chain's links and signed heads. The registers of *gyrocal-records*(1) read that copy.

Every row is named by the station's identity (the *station.id* of its station file, and the
*station* this file gives its journal), by the journal's identity and by the journal's own
identifiers, so two stations never collide and a row copied twice is one row. A session whose
station file names another station than its journal's entry is refused: nothing of it is
written (the station's and the journal's rows are written with a journal's first copied
session), only one row of the table *refused_sessions* with the reason, which the log gives
too and *gyrocal records refused* lists (docs/records.md "The registers"); the row is deleted
when the session is copied, once the journal is listed under its own station.

Without *--once* it runs until SIGTERM, looking at each journal every *poll_ms*; a journal is
read only when it moved (SQLite's data_version), so the copy lags a committing station by
about *poll_ms* plus the copy itself.

# OPTIONS

*--config* _FILE_
	The configuration. Default: _/etc/gyrocal/archive.yaml_.

*--once*
	One pass over every journal, then exit: for a timer or cron. Exit 1 when the database
	cannot be reached or a journal or session could not be copied.

*--verify*
	Recompute every session's hash chain from PostgreSQL's copy and print one line a session:
	"station S journal J: journal chain of session X: N rows, intact" or, for a broken one,
	"station S journal J: session X: readings row 143 (chain 151): altered: ...", the first bad
	link as *gyrocal verify* names it (the copy is put back into a scratch journal in _/tmp_ and
	the journal's own verifier walks it). Exit 1 when any chain is broken.

*--station* _ID_
	With *--verify*: only that station's journals.

*-v*, *--verbose*
	Log every session copied.

*migrate*
	Apply the schema's pending migrations (numbered, embedded in the program), all in one
	transaction, each recorded in the table *schema_migrations*. The archiver refuses to copy
	into a schema of another version than its own.

*serve*
	Serve the records page, the registers of *gyrocal-records*(1) read-only (each
	certificate version's issued PDF and DCC to download, the refused sessions), on
	*--listen* (default 127.0.0.1:8471; a loopback address only, port 0 lets the kernel
	choose) until SIGTERM, printing "records page on http://ADDRESS:PORT/" once listening.
	The page requests nothing from another origin; its API (GET /api/records/...) answers
	a bearer token of scope _records_ from *--tokens* (default
	_/var/lib/gyrocal-archive/tokens.json_, read again on each request), 401 without one,
	403 for another scope. The database is *--database*, else the configuration's; connect
	it as a member of *gyrocal_reader*. docs/records.md "The page".

*token create* *--name* _NAME_, *token revoke* *--name* _NAME_
	Make a token of scope _records_ for the page and print it alone, once (the file, mode
	0600, keeps its salted SHA-256 hash, as gyrocald's tokens file does), or revoke it.

# CONFIGURATION

The file is a YAML mapping, read once at start; every problem is reported at
_file:line:column_ with its key and the program exits 2. Unknown keys are errors.

*database:* _CONNINFO_
	Required. A libpq connection string or URI, without a password: *"service=gyrocal"* (a
	service of the libpq service file) or *"postgresql://gyrocal_archiver@db.lab/gyrocal"*. A
	value naming a password is refused.

*journals: [{path, station}]*
	Required. The journals to follow: *path* the station's SQLite journal (relative paths
	resolve against this file's folder), *station* the station's identity, its station file's
	*station.id* (letters, digits, "-", "\_", "."; at most 64).

*poll_ms:* _MS_
	How often each journal is looked at, 50 to 2000. Default: 500.

# PASSWORD

The password is never in _archive.yaml_. libpq reads it from a password file,
_~/.pgpass_ or the file *PGPASSFILE* names (mode 0600), or the service file
(*PGSERVICEFILE*, _~/.pg\_service.conf_) that *service=* names. Under systemd, give the unit
one readable by its user alone, in a drop-in (*systemctl edit gyrocal-archive*):

```
[Service]
Environment=PGSERVICEFILE=/etc/gyrocal/pg_service.conf
Environment=PGPASSFILE=/etc/gyrocal/archive.pgpass
```

# ROLES

The first migration makes two roles when they do not exist: *gyrocal_writer*, granted what
the archiver writes, and *gyrocal_reader*, granted SELECT on every table. The archiver
logs in as a role that is a member of *gyrocal_writer* (and owns no more); everything else,
*gyrocal records* included, as a member of *gyrocal_reader*. *migrate* is run once, by the
owner of the database.

# FILES

_/etc/gyrocal/archive.yaml_
	The configuration.

_/var/lib/gyrocal-archive/tokens.json_
	The records page's tokens (*serve*, *token*).

_gyrocal-archive.service_
	The systemd unit: user *gyrocal-archive* in group *gyrocal* (the journals are
	group-readable), the journals' folder read-only, hardened as *gyrocald.service*:
	*systemd-analyze security --offline=yes* rates it 1.0 (systemd 252), and the test
	systemd.archive_unit_exposure_at_most_1_4 holds it to gyrocald.service's bound, 1.4.

# EXIT STATUS

0 on success; 1 when a pass, the migration or a chain failed; 2 for a bad command line or
configuration.

# SEE ALSO

*gyrocald*(8), *gyrocal*(1), *gyrocal-records*(1), *gyrocald.yaml*(5)
