"""Archive rows for the registers' tests and benchmark (issue 26; docs/records.md "Scale"),
generated inside PostgreSQL from one template session rather than by running sessions.

load_sql(stations, sessions) is one transaction of INSERT ... SELECT over
generate_series(station) x generate_series(session) into the archive's tables
(archive/migrations): per session 249 readings, a result value with K, E and R among ~30 KB of
other fields, an issued certificate with a 4 KiB PDF that does not compress, three standards.
Station s, session n: the lab-wide index g = s * sessions + n; instrument SN-(g % serials), customer
"Customer (g % 40)", certificate GC-2026-(g + 1) on day 2024-01-01 + (g % 730), K = 2768.3 +
0.0001 g; every 25th session's certificate is corrected once (GC-2026-C(g + 1), the next day);
standards TT-s (turntable), TRG-s (trigger) and ENV-(s % 5) (environment, shared by stations s
and s + 5), due 2026-03-31 + 30 s + len(role) days.

The formulas are the tests' reference: they compute what the registers must answer from them,
never from the registers' output.
"""

import datetime
import hashlib

READINGS = 249
SERIALS = 200


def index(s, n, sessions):
    return s * sessions + n


def serial_of(g, serials=SERIALS):
    return f"SN-{g % serials:04d}"


def day_of(g):
    return (datetime.date(2024, 1, 1) + datetime.timedelta(days=g % 730)).isoformat()


def k_of(g):
    return 2768.3 + 0.0001 * g


def due_of(s, role):
    return (datetime.date(2026, 3, 31) + datetime.timedelta(days=30 * s + len(role))).isoformat()


def pdf_of(g, corrected=False):
    """The certificate's PDF bytes as load_sql makes them: 256 MD5 digests."""
    sep = "," if corrected else "."
    return b"".join(hashlib.md5(f"{g}{sep}{b}".encode()).digest() for b in range(1, 257))


def standard_serial(s, role):
    return {"turntable": f"TT-{s:02d}", "trigger": f"TRG-{s:02d}"}.get(role, f"ENV-{s % 5:02d}")


def load_sql(stations, sessions, serials=SERIALS):
    """One INSERT ... SELECT per table over generate_series(station) x generate_series(session);
    station s, session n: the lab-wide index g = s * sessions + n names the instrument
    (g % 200), the customer, the certificate's number and the date."""
    grid = (f"generate_series(0, {stations - 1}) AS st(s) "
            f"CROSS JOIN generate_series(0, {sessions - 1}) AS se(n)")
    station = "'bay-' || lpad(s::text, 2, '0')"
    journal = "'journal-' || lpad(s::text, 2, '0')"
    sid = "'S' || lpad(n::text, 4, '0')"
    g = f"(s * {sessions} + n)"
    serial = f"'SN-' || lpad(({g} % {serials})::text, 4, '0')"
    day = f"(date '2024-01-01' + ({g} % 730))"
    return f"""
BEGIN;
INSERT INTO stations (station_id, name)
  SELECT {station}, 'bench station ' || s FROM generate_series(0, {stations - 1}) AS st(s);
INSERT INTO journals (station_id, journal_id, path, schema_version)
  SELECT {station}, {journal}, '/var/lib/gyrocald/journal.sqlite', 6
  FROM generate_series(0, {stations - 1}) AS st(s);
INSERT INTO sessions (station_id, journal_id, id, state, station_file, station_sha256,
    station_snapshot, procedure_file, procedure_sha256, procedure_snapshot, instrument_model,
    instrument_serial, operator, unattended, created_at, updated_at, state_reason,
    instrument_manufacturer, customer_name, customer_address, laboratory_file,
    laboratory_snapshot, overrides, language, chain_genesis, chain_head_seq, chain_head_hash)
  SELECT {station}, {journal}, {sid}, 'finished', 'sim.yaml', md5(s::text) || md5(s::text),
    repeat('turntable: {{ serial: TT }}  # station snapshot ', 120), 'clause7/full.yaml',
    md5('p') || md5('p'), repeat('steps: [ ... ] ', 300), 'FOG-1', {serial}, 'alice', 0,
    to_char({day}, 'YYYY-MM-DD') || 'T08:00:00Z', to_char({day}, 'YYYY-MM-DD') || 'T16:00:00Z',
    '', 'Example Gyro Works', 'Customer ' || ({g} % 40), 'Street ' || ({g} % 40),
    'laboratory.yaml', repeat('signatories: ', 50), '', 'zh-en', md5({g}::text), 400,
    md5({g}::text || 'head')
  FROM {grid};
INSERT INTO readings (station_id, journal_id, session_id, chain_seq, id, run_key,
    reading_index, trigger_id, station_time_s, host_time, item, repeat, rate_deg_s, pointing,
    point_deg, t_s, table_deg, gyro_counts, gyro_deg, temperature_c, humidity_pct, flags,
    chain_hash)
  SELECT {station}, {journal}, {sid}, 10 + i, {g} * {READINGS} + i, 'run-' || (i / 10), i,
    i, 100.0 * i, to_char({day}, 'YYYY-MM-DD') || 'T09:00:00Z',
    CASE WHEN i < 60 THEN 'K' WHEN i < 100 THEN 'Bs' ELSE 'E' END, i % 6, 60.0, 'up',
    (i % 24) * 15.0, 1.0, (i % 24) * 15.0 + 1e-5 * (i % 7), 2768.3 * (i % 24) * 15.0,
    (i % 24) * 15.0, 20.0 + 0.01 * (i % 10), 45.0, '', md5({g}::text || i::text)
  FROM {grid} CROSS JOIN generate_series(0, {READINGS - 1}) AS r(i);
INSERT INTO results (station_id, journal_id, session_id, results_json)
  SELECT {station}, {journal}, {sid}, jsonb_build_object(
    'K', jsonb_build_object('value', 2768.3 + 0.0001 * {g}, 'unit', 'counts/deg'),
    'items', jsonb_build_array(
      jsonb_build_object('id', 'K', 'value', 2768.3 + 0.0001 * {g}, 'U', 0.011),
      jsonb_build_object('id', 'Kl', 'value', 0.0068, 'U', 0.0011),
      jsonb_build_object('id', 'E', 'value', 1.5 + 0.001 * ({g} % 100), 'U', 0.35),
      jsonb_build_object('id', 'R', 'value', 0.2 + 0.0001 * ({g} % 100), 'U', 0.05)),
    'session', jsonb_build_object('id', {sid}, 'date', to_char({day}, 'YYYY-MM-DD')),
    'points', (SELECT jsonb_agg(jsonb_build_object('point_deg', p * 15, 'E_arcsec', 0.1 * p,
                                                   'readings', repeat('x', 1200)))
               FROM generate_series(0, 23) AS pt(p)))::text
  FROM {grid};
INSERT INTO issued_certificates (station_id, journal_id, session_id, chain_seq, serial, number,
    signatory, signatory_function, issued_by, issued_at, replaces, correction, reason, pdf, xml,
    chain_hash)
  SELECT {station}, {journal}, {sid}, 300, n + 1, 'GC-2026-' || lpad(({g} + 1)::text, 5, '0'),
    'Li Wei', 'head of laboratory', 'Li Wei', to_char({day}, 'YYYY-MM-DD') || 'T17:00:00Z',
    '', '', '',
    (SELECT decode(string_agg(md5({g}::text || '.' || b::text), '' ORDER BY b), 'hex')
     FROM generate_series(1, 256) AS pdf(b)),
    repeat('<dcc:item/>', 400), md5({g}::text || 'c')
  FROM {grid};
INSERT INTO issued_certificates (station_id, journal_id, session_id, chain_seq, serial, number,
    signatory, signatory_function, issued_by, issued_at, replaces, correction, reason, pdf, xml,
    chain_hash)
  SELECT {station}, {journal}, {sid}, 301, {sessions} + n + 1,
    'GC-2026-C' || lpad(({g} + 1)::text, 5, '0'), 'Li Wei', 'head of laboratory', 'Li Wei',
    to_char({day} + 1, 'YYYY-MM-DD') || 'T10:00:00Z', 'GC-2026-' || lpad(({g} + 1)::text, 5, '0'),
    'amendment', 'the customer''s address',
    (SELECT decode(string_agg(md5({g}::text || ',' || b::text), '' ORDER BY b), 'hex')
     FROM generate_series(1, 256) AS pdf(b)),
    repeat('<dcc:item/>', 400), md5({g}::text || 'a')
  FROM {grid} WHERE n % 25 = 0;
INSERT INTO standards (station_id, journal_id, session_id, role, manufacturer, model, serial,
    certificate, calibrated_by, due)
  SELECT {station}, {journal}, {sid}, role.name, 'Maker', role.name || ' model',
    CASE role.name WHEN 'turntable' THEN 'TT-' || lpad(s::text, 2, '0')
                   WHEN 'trigger' THEN 'TRG-' || lpad(s::text, 2, '0')
                   ELSE 'ENV-' || lpad((s % 5)::text, 2, '0') END,
    'CAL-' || role.name || '-' || s, 'NIM', date '2026-03-31' + 30 * s + length(role.name)
  FROM {grid} CROSS JOIN (VALUES ('turntable'), ('trigger'), ('environment')) AS role(name);
COMMIT;
ANALYZE;
"""
