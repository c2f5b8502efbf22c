-- The journal schema of release 0.1 (schema version 1), frozen: the migration test
-- builds a version 1 journal from it.
CREATE TABLE sessions (
    id                 TEXT PRIMARY KEY NOT NULL,
    state              TEXT NOT NULL CHECK (state IN ('created', 'running', 'paused',
                           'suspended', 'finished', 'aborted', 'broken')),
    station_file       TEXT NOT NULL,
    station_sha256     TEXT NOT NULL,
    station_snapshot   TEXT NOT NULL,
    procedure_file     TEXT NOT NULL,
    procedure_sha256   TEXT NOT NULL,
    procedure_snapshot TEXT NOT NULL,
    instrument_model   TEXT NOT NULL,
    instrument_serial  TEXT NOT NULL,
    operator           TEXT NOT NULL,
    unattended         INTEGER NOT NULL CHECK (unattended IN (0, 1)),
    created_at         TEXT NOT NULL,
    updated_at         TEXT NOT NULL,
    state_reason       TEXT NOT NULL DEFAULT '',
    broken_reason      TEXT
);
CREATE TABLE events (
    id             INTEGER PRIMARY KEY,
    session_id     TEXT NOT NULL REFERENCES sessions (id),
    seq            INTEGER NOT NULL CHECK (seq >= 1),
    kind           TEXT NOT NULL CHECK (kind IN ('start', 'step', 'pause', 'suspend', 'resume',
                       'fault', 'prompt', 'confirm', 'abort', 'finish', 'broken')),
    reason         TEXT NOT NULL DEFAULT '',
    station_time_s REAL,
    wall_time      TEXT NOT NULL,
    UNIQUE (session_id, seq)
);
CREATE TABLE runs (
    session_id   TEXT NOT NULL REFERENCES sessions (id),
    run_key      TEXT NOT NULL,
    run_index    INTEGER NOT NULL CHECK (run_index >= 0),
    state        TEXT NOT NULL CHECK (state IN ('started', 'committed')),
    started_at   TEXT NOT NULL,
    committed_at TEXT,
    PRIMARY KEY (session_id, run_key)
);
CREATE TABLE readings (
    id             INTEGER PRIMARY KEY,
    session_id     TEXT NOT NULL,
    run_key        TEXT NOT NULL,
    reading_index  INTEGER NOT NULL CHECK (reading_index >= 0),
    trigger_id     INTEGER NOT NULL CHECK (trigger_id >= 0),
    station_time_s REAL,
    host_time      TEXT NOT NULL,
    item           TEXT NOT NULL CHECK (item IN ('K', 'Bs', 'E')),
    repeat         INTEGER,
    rate_deg_s     REAL,
    pointing       TEXT CHECK (pointing IN ('up', 'north', 'south', 'east', 'west')),
    point_deg      REAL,
    t_s            REAL,
    table_deg      REAL,
    gyro_counts    INTEGER,
    gyro_deg       REAL,
    UNIQUE (session_id, reading_index),
    FOREIGN KEY (session_id, run_key) REFERENCES runs (session_id, run_key)
);
CREATE INDEX readings_by_run ON readings (session_id, run_key);
CREATE TABLE results (
    session_id   TEXT PRIMARY KEY NOT NULL REFERENCES sessions (id),
    results_json TEXT NOT NULL
);
CREATE TABLE certificates (
    session_id TEXT PRIMARY KEY NOT NULL REFERENCES sessions (id),
    pdf        BLOB NOT NULL
);
PRAGMA user_version = 1;
