gyrocal-records(1)

# NAME

gyrocal-records - the laboratory's registers across stations, from the PostgreSQL archive

# SYNOPSIS

*gyrocal records certificates* [*--number* _N_] [*--serial* _S_] [*--customer* _C_] [*--since* _DATE_] [*--until* _DATE_] [*--station* _ID_] [*--json*] [*--write-pdf* _FILE_] [*--write-dcc* _FILE_] [*--version* _V_]

*gyrocal records instrument* _SERIAL_ [*--json*] [*--plot* _FILE.pdf_|_FILE.svg_]

*gyrocal records standards* [*--due-before* _DATE_] [*--json*]

*gyrocal records used-by* _SERIAL_ [*--since* _DATE_] [*--json*]

*gyrocal records refused* [*--json*]

Each also takes *--database* _CONNINFO_ and *--config* _FILE_.

# DESCRIPTION

The registers a laboratory's quality manager asks every day, over every station at once: its
certificates, an instrument's calibrations, its standards and the certificates a standard was
used for. They are read from the PostgreSQL archive that *gyrocal-archive*(8) fills from the
stations' journals, never from a daemon; the same registers are the records page that
*gyrocal-archive serve* shows. The commands only read: each query runs in a READ ONLY
transaction, as a role that should hold SELECT only (ROLES).

The database is *--database* (a libpq connection string or URI, "service=gyrocal",
"postgresql:///gyrocal?host=/run/postgresql"), else *$PGSERVICE* (and libpq's other PG\*
variables) when it is set and no *--config* is given, else the *database* of the archive's
configuration (*--config*, default _/etc/gyrocal/archive.yaml_, gyrocal-archive(8)). The
password is never on the command line: libpq reads it from a service file or _PGPASSFILE_.

Dates are _YYYY-MM-DD_ (UTC) and inclusive. *--json* prints the register as one JSON object.

# COMMANDS

*certificates*
	The issued certificates the filters choose, in the order they were issued: number,
	version, state, what it replaces and what replaced it, when, the station, the
	instrument's serial and the customer. *--number* and *--serial* match exactly,
	*--customer* any part of the customer's name (letter case aside), *--since* and
	*--until* the day of issue, *--station* the station's id. A correction (*gyrocal
	issue --replaces*) is a new certificate under a new number that names the one it
	replaces: the certificates so linked are one certificate's versions, 1 the first
	issued; a version is *current* until a later one replaces it, then *replaced*.

	*--write-pdf* _FILE_ and *--write-dcc* _FILE_ write the PDF and the DCC (XML) of the one
	certificate the filters find (exit 1 when they find none or several), byte for byte as
	issued: the same bytes *gyrocal certificate* gave at the station. With *--version* _V_,
	those of version _V_ of that certificate instead.

*instrument* _SERIAL_
	Every calibration of the instrument, oldest first: the date, station, session, its
	current certificate, and K, E and R each with its expanded uncertainty U, as the
	archived result value (results.json) states them; "-" where an item was not measured.
	*--plot* also draws K and E against the date, each with its U as a bar, to a PDF or an
	SVG (by the file's extension).

*standards*
	Every standard of every station, as the station's newest archived session lists it
	(turntable, trigger, environment sensor: serial, model, its own certificate and who
	calibrated it), by due date, soonest first. *--due-before* _DATE_: only those due
	before it (the "which fall due next month" question).

*used-by* _SERIAL_
	Every certificate whose session used the standard _SERIAL_, on any station (the recall
	question, when a standard is found out of tolerance), in the order issued; *--since*
	_DATE_ only those issued on or after it.

*refused*
	Every session *gyrocal-archive*(8) refused to copy, the latest refusal first: when it
	was refused (first and last), the station archive.yaml lists its journal under, the
	session, the station its station file states, the journal's path and identity, and the
	reason as the archiver's log gives it. Such a session is in no other register: nothing
	else of it is archived. A refusal is listed until the session is in the archive, under
	its own station. "(none)" when there is none; exit 1, saying to run *gyrocal-archive
	migrate*, on an archive whose schema predates migration 3.

# ROLES

Migration 001 makes two roles, *gyrocal_writer* (the archiver: INSERT, UPDATE) and
*gyrocal_reader* (SELECT); migration 002 gives *gyrocal_reader* SELECT on every table,
present and future. A laboratory logs its readers in as members of *gyrocal_reader*:

```
CREATE ROLE quality_manager LOGIN IN ROLE gyrocal_reader;
```

and only *gyrocal-archive* connects as a member of *gyrocal_writer*.

# EXIT STATUS

0 success; 1 the archive cannot be reached or a query failed, or *--write-pdf* found no
single certificate (the reason on standard error); 2 bad usage (a date not YYYY-MM-DD).

# EXAMPLES

```
gyrocal records certificates --number GC-2026-0117
gyrocal records certificates --serial SN-0042 --write-pdf old.pdf --version 1
gyrocal records instrument SN-0042 --plot sn-0042.pdf
gyrocal records standards --due-before 2027-02-01
gyrocal records used-by SIM-T-0001 --since 2026-06-30 --json
gyrocal records refused
```

# SEE ALSO

*gyrocal*(1), *gyrocal-archive*(8), docs/records.md
