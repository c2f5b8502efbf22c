-- Issue 26 item 1: the laboratory's copy of its stations' journals (docs/archive.md "Schema").
-- Every row is named by the station (station.id of the station file, or the archive.yaml entry
-- that names the journal), the journal (its identity, journal_identity.uuid) and the journal's
-- own ids, so two stations never collide and a copy made twice is the same row.
-- Columns keep the journal's names and values as stored (SQLite's INTEGER as bigint, REAL as
-- double precision, BLOB as bytea), so `gyrocal-archive --verify` recomputes each chain from
-- them with the journal's own hash rule. Applied once by `gyrocal-archive migrate`, in one
-- transaction, and recorded in schema_migrations.

CREATE TABLE stations (
    station_id  text PRIMARY KEY,
    name        text NOT NULL DEFAULT '',
    location    text NOT NULL DEFAULT '',
    first_seen  timestamptz NOT NULL DEFAULT now()
);

-- One journal file of a station, and the archiver's progress over it.
CREATE TABLE journals (
    station_id     text NOT NULL REFERENCES stations (station_id),
    journal_id     text NOT NULL,  -- journal_identity.uuid
    path           text NOT NULL,  -- where the archiver last read it
    schema_version integer NOT NULL,
    last_copied_at timestamptz,
    PRIMARY KEY (station_id, journal_id)
);

-- The journal's sessions table, with its snapshots (station file, procedure, laboratory).
-- Mutable columns (state, updated_at, the head) are updated as the journal moves them.
CREATE TABLE sessions (
    station_id              text NOT NULL,
    journal_id              text NOT NULL,
    id                      text NOT NULL,
    state                   text NOT NULL,
    station_file            text NOT NULL,
    station_sha256          text NOT NULL,
    station_snapshot        text NOT NULL,
    procedure_file          text NOT NULL,
    procedure_sha256        text NOT NULL,
    procedure_snapshot      text NOT NULL,
    instrument_model        text NOT NULL,
    instrument_serial       text NOT NULL,
    operator                text NOT NULL,
    unattended              bigint NOT NULL,
    created_at              text NOT NULL,
    updated_at              text NOT NULL,
    state_reason            text NOT NULL,
    broken_reason           text,
    instrument_manufacturer text NOT NULL,
    customer_name           text NOT NULL,
    customer_address        text NOT NULL,
    laboratory_file         text NOT NULL,
    laboratory_snapshot     text NOT NULL,
    overrides               text NOT NULL,
    language                text NOT NULL,
    chain_genesis           text NOT NULL,
    chain_head_seq          bigint NOT NULL,
    chain_head_hash         text NOT NULL,
    -- The archiver's high-water mark for the session: every chained row up to this link is
    -- here, committed in the same transaction as those rows.
    archived_seq            bigint NOT NULL DEFAULT 0,
    archived_signature      text NOT NULL DEFAULT '',
    PRIMARY KEY (station_id, journal_id, id),
    FOREIGN KEY (station_id, journal_id) REFERENCES journals (station_id, journal_id)
);
CREATE INDEX sessions_by_serial ON sessions (instrument_serial);
CREATE INDEX sessions_by_customer ON sessions (customer_name);
CREATE INDEX sessions_by_created ON sessions (created_at);

CREATE TABLE procedure_files (
    station_id text NOT NULL,
    journal_id text NOT NULL,
    session_id text NOT NULL,
    ord        bigint NOT NULL,
    name       text NOT NULL,
    sha256     text NOT NULL,
    text       text NOT NULL,
    PRIMARY KEY (station_id, journal_id, session_id, ord),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);

-- Chained tables. A chained row is keyed by its link (session, chain_seq), which the journal
-- never reuses (a discarded row keeps its place as a tombstone), while a SQLite rowid may be
-- reused after a discard.
CREATE TABLE events (
    station_id     text NOT NULL,
    journal_id     text NOT NULL,
    session_id     text NOT NULL,
    chain_seq      bigint NOT NULL,
    id             bigint NOT NULL,
    seq            bigint NOT NULL,
    kind           text NOT NULL,
    reason         text NOT NULL,
    station_time_s double precision,
    wall_time      text NOT NULL,
    chain_hash     text,
    PRIMARY KEY (station_id, journal_id, session_id, chain_seq),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);

-- Runs are updated in place (started, then committed with its link).
CREATE TABLE runs (
    station_id         text NOT NULL,
    journal_id         text NOT NULL,
    session_id         text NOT NULL,
    run_key            text NOT NULL,
    run_index          bigint NOT NULL,
    state              text NOT NULL,
    started_at         text NOT NULL,
    committed_at       text,
    end_station_time_s double precision,
    chain_seq          bigint,
    chain_hash         text,
    PRIMARY KEY (station_id, journal_id, session_id, run_key),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);

CREATE TABLE readings (
    station_id     text NOT NULL,
    journal_id     text NOT NULL,
    session_id     text NOT NULL,
    chain_seq      bigint NOT NULL,
    id             bigint NOT NULL,
    run_key        text NOT NULL,
    reading_index  bigint NOT NULL,
    trigger_id     bigint NOT NULL,
    station_time_s double precision,
    host_time      text NOT NULL,
    item           text NOT NULL,
    repeat         bigint,
    rate_deg_s     double precision,
    pointing       text,
    point_deg      double precision,
    t_s            double precision,
    table_deg      double precision,
    gyro_counts    double precision,  -- the journal's INTEGER column holds a fraction as REAL
    gyro_deg       double precision,
    temperature_c  double precision,
    humidity_pct   double precision,
    flags          text,
    chain_hash     text,
    PRIMARY KEY (station_id, journal_id, session_id, chain_seq),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);
CREATE INDEX readings_by_index ON readings (station_id, journal_id, session_id, reading_index);

CREATE TABLE flags (
    station_id text NOT NULL,
    journal_id text NOT NULL,
    session_id text NOT NULL,
    chain_seq  bigint NOT NULL,
    id         bigint NOT NULL,
    run_key    text,
    code       text NOT NULL,
    message    text NOT NULL,
    chain_hash text,
    PRIMARY KEY (station_id, journal_id, session_id, chain_seq),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);

CREATE TABLE device_stats (
    station_id       text NOT NULL,
    journal_id       text NOT NULL,
    session_id       text NOT NULL,
    chain_seq        bigint NOT NULL,
    id               bigint NOT NULL,
    run_key          text NOT NULL,
    role             text NOT NULL,
    device           text NOT NULL,
    requests         bigint NOT NULL,
    errors           bigint NOT NULL,
    timeouts         bigint NOT NULL,
    retries          bigint NOT NULL,
    reconnects       bigint NOT NULL,
    frames_lost      bigint NOT NULL,
    frames_duplicate bigint NOT NULL,
    frames_late      bigint NOT NULL,
    garbage          bigint NOT NULL,
    bad_checksums    bigint NOT NULL,
    last_error       text NOT NULL,
    chain_hash       text,
    PRIMARY KEY (station_id, journal_id, session_id, chain_seq),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);

-- Certificates as issued (17025 7.8.8): the PDF and the DCC as stored, the number, and which
-- number each replaces (`replaces`; `correction` amendment or substitution). The serial is the
-- journal's, across the journal.
CREATE TABLE issued_certificates (
    station_id         text NOT NULL,
    journal_id         text NOT NULL,
    session_id         text NOT NULL,
    chain_seq          bigint NOT NULL,
    serial             bigint NOT NULL,
    number             text NOT NULL,
    signatory          text NOT NULL,
    signatory_function text NOT NULL,
    issued_by          text NOT NULL,
    issued_at          text NOT NULL,
    replaces           text NOT NULL,
    correction         text NOT NULL,
    reason             text NOT NULL,
    pdf                bytea NOT NULL,
    xml                text NOT NULL,
    chain_hash         text,
    PRIMARY KEY (station_id, journal_id, session_id, chain_seq),
    UNIQUE (station_id, journal_id, serial),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);
CREATE INDEX issued_by_number ON issued_certificates (number);

CREATE TABLE chain_discarded (
    station_id      text NOT NULL,
    journal_id      text NOT NULL,
    session_id      text NOT NULL,
    chain_seq       bigint NOT NULL,
    id              bigint NOT NULL,
    table_name      text NOT NULL,
    row_id          bigint NOT NULL,
    discarded_seq   bigint NOT NULL,
    discarded_hash  text NOT NULL,
    discarded_bytes bytea,
    reason          text NOT NULL,
    discarded_at    text NOT NULL,
    chain_hash      text,
    PRIMARY KEY (station_id, journal_id, session_id, chain_seq),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);

CREATE TABLE static_chunks (
    station_id   text NOT NULL,
    journal_id   text NOT NULL,
    session_id   text NOT NULL,
    chain_seq    bigint NOT NULL,
    id           bigint NOT NULL,
    run_key      text NOT NULL,
    record       bigint NOT NULL,
    segment      bigint NOT NULL,
    chunk        bigint NOT NULL,
    first_sample bigint NOT NULL,
    samples      bigint NOT NULL,
    rate_hz      double precision NOT NULL,
    t0_s         double precision,
    counts       bytea NOT NULL,
    host_time    text NOT NULL,
    chain_hash   text,
    PRIMARY KEY (station_id, journal_id, session_id, chain_seq),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);

-- The chain's signed heads and the keys that signed them.
CREATE TABLE station_keys (
    station_id  text NOT NULL,
    journal_id  text NOT NULL,
    fingerprint text NOT NULL,
    public_key  bytea NOT NULL,
    recorded_at text NOT NULL,
    PRIMARY KEY (station_id, journal_id, fingerprint),
    FOREIGN KEY (station_id, journal_id) REFERENCES journals (station_id, journal_id)
);
CREATE TABLE chain_heads (
    station_id      text NOT NULL,
    journal_id      text NOT NULL,
    session_id      text NOT NULL,
    head_seq        bigint NOT NULL,
    head_hash       text NOT NULL,
    key_fingerprint text NOT NULL,
    signature       bytea NOT NULL,
    signed_at       text NOT NULL,
    PRIMARY KEY (station_id, journal_id, session_id, head_seq),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);

-- The result value (results.json) and the session's draft certificate; replaced when the
-- journal replaces them (a reanalysis).
CREATE TABLE results (
    station_id   text NOT NULL,
    journal_id   text NOT NULL,
    session_id   text NOT NULL,
    results_json text NOT NULL,
    PRIMARY KEY (station_id, journal_id, session_id),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);
CREATE TABLE certificates (
    station_id text NOT NULL,
    journal_id text NOT NULL,
    session_id text NOT NULL,
    pdf        bytea NOT NULL,
    xml        text NOT NULL,
    PRIMARY KEY (station_id, journal_id, session_id),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);

-- The standards each session's station file states (its snapshot: turntable, trigger,
-- environment), with their own certificates and due dates (17025 6.4, 6.5): the registers'
-- "standards" and "used-by" read these.
CREATE TABLE standards (
    station_id    text NOT NULL,
    journal_id    text NOT NULL,
    session_id    text NOT NULL,
    role          text NOT NULL,  -- turntable, trigger, environment
    manufacturer  text NOT NULL,
    model         text NOT NULL,
    serial        text NOT NULL,
    certificate   text NOT NULL,
    calibrated_by text NOT NULL,
    due           date,           -- NULL when the station file states none
    PRIMARY KEY (station_id, journal_id, session_id, role),
    FOREIGN KEY (station_id, journal_id, session_id) REFERENCES sessions (station_id, journal_id, id)
);
CREATE INDEX standards_by_serial ON standards (serial);

-- Roles (docs/archive.md "Roles"): the archiver writes, everything else reads. Made here when
-- missing, so a laboratory's DBA can also make them beforehand with its own options.
DO $$
BEGIN
    IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = 'gyrocal_reader') THEN
        CREATE ROLE gyrocal_reader NOLOGIN;
    END IF;
    IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = 'gyrocal_writer') THEN
        CREATE ROLE gyrocal_writer NOLOGIN;
    END IF;
END
$$;
GRANT USAGE ON SCHEMA public TO gyrocal_reader, gyrocal_writer;
GRANT SELECT ON ALL TABLES IN SCHEMA public TO gyrocal_reader;
GRANT SELECT, INSERT, UPDATE, DELETE ON ALL TABLES IN SCHEMA public TO gyrocal_writer;
