-- A journal of schema 4 as gyrocal 0.3.0 (a3057f8) wrote it: session 'v4', run r0 interrupted after two
-- readings (links 2, 3) and discarded (their seq and hash in chain_discarded), redone, then r1;
-- 13 links. Made with the Journal API of that commit, dumped by sqlite3 .dump; the migration to
-- 5 must open it and verify it (tests/unit/journal/tombstone_test.cpp).
PRAGMA foreign_keys=OFF;
BEGIN TRANSACTION;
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
, instrument_manufacturer TEXT NOT NULL DEFAULT '', customer_name TEXT NOT NULL DEFAULT '', customer_address TEXT NOT NULL DEFAULT '', laboratory_file TEXT NOT NULL DEFAULT '', laboratory_snapshot TEXT NOT NULL DEFAULT '', overrides TEXT NOT NULL DEFAULT '', language TEXT NOT NULL DEFAULT 'zh-en', chain_genesis TEXT NOT NULL DEFAULT '', chain_head_seq INTEGER NOT NULL DEFAULT 0, chain_head_hash TEXT NOT NULL DEFAULT '');
INSERT INTO sessions VALUES('v4','finished','stations/sim.yaml','aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa',replace('station: sim\n','\n',char(10)),'procedures/full.yaml','bbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbbb',replace('procedure: full\n','\n',char(10)),'GG-100','SN42','ada',0,'2026-12-01T00:00:00Z','2026-12-24T15:12:45.839Z','all runs committed',NULL,'','','','','','','zh-en','deb90c449e56cdc4b15603186ba3786612b3415df787bcc0873436963bccc729',13,'a8326b6f54329e11dd3054349b3999b4f83dff8f17cc7dc7b5da1698f4d208ee');
CREATE TABLE runs (
    session_id   TEXT NOT NULL REFERENCES sessions (id),
    run_key      TEXT NOT NULL,
    run_index    INTEGER NOT NULL CHECK (run_index >= 0),
    state        TEXT NOT NULL CHECK (state IN ('started', 'committed')),
    started_at   TEXT NOT NULL,
    committed_at TEXT, end_station_time_s REAL, chain_seq INTEGER, chain_hash TEXT,
    PRIMARY KEY (session_id, run_key)
);
INSERT INTO runs VALUES('v4','r0',0,'committed','2026-12-24T15:12:45.815Z','2026-12-24T15:12:45.831Z',30.0,8,'caecf26b8ef789b8a51536e7830cce2e22145035c5ad90cf65f2363944d912c5');
INSERT INTO runs VALUES('v4','r1',1,'committed','2026-12-24T15:12:45.832Z','2026-12-24T15:12:45.838Z',60.0,12,'2d1385fc3514838887c5374bb1292df83ce56f2817e15368fc2d76258e4cca30');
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
    gyro_counts    INTEGER,  -- the mean of the latched counts; SQLite keeps a fraction as REAL
    gyro_deg       REAL, temperature_c REAL, humidity_pct REAL, flags TEXT, chain_seq INTEGER, chain_hash TEXT,
    UNIQUE (session_id, reading_index),
    FOREIGN KEY (session_id, run_key) REFERENCES runs (session_id, run_key)
);
INSERT INTO readings VALUES(1,'v4','r0',0,100,0.0,'2026-12-24T15:12:45.826Z','K',NULL,NULL,NULL,360.0,1.5,NULL,1000,NULL,NULL,NULL,'',6,'e0a8962354f307de417f2b153965df7ec3bb5e67a637cecdfe89b4fc0251cf4e');
INSERT INTO readings VALUES(2,'v4','r0',1,101,10.0,'2026-12-24T15:12:45.830Z','K',NULL,NULL,NULL,360.0,1.5,NULL,1001,NULL,NULL,NULL,'',7,'731eef04c3f63c07d367ffa35109e1f3b018e40c08c0924f49ed4610defb27d2');
INSERT INTO readings VALUES(3,'v4','r1',2,102,20.0,'2026-12-24T15:12:45.832Z','K',NULL,NULL,NULL,360.0,1.5,NULL,1002,NULL,NULL,NULL,'',11,'f7d101b3079e41a0017fcbf042766ac4472ed1ed11b2ee8aa2e234eaedd1d597');
CREATE TABLE results (
    session_id   TEXT PRIMARY KEY NOT NULL REFERENCES sessions (id),
    results_json TEXT NOT NULL
);
CREATE TABLE certificates (
    session_id TEXT PRIMARY KEY NOT NULL REFERENCES sessions (id),
    pdf        BLOB NOT NULL
, xml TEXT NOT NULL DEFAULT '');
CREATE TABLE flags (
    id         INTEGER PRIMARY KEY,
    session_id TEXT NOT NULL REFERENCES sessions (id),
    run_key    TEXT,
    code       TEXT NOT NULL,
    message    TEXT NOT NULL
, chain_seq INTEGER, chain_hash TEXT);
INSERT INTO flags VALUES(1,'v4','r0','environment','21.6 C',9,'243cc3a3a2a1843a54090de1885cf5b0a74b61cd728ac3945f117f696e8ade42');
CREATE TABLE device_stats (
    id               INTEGER PRIMARY KEY,
    session_id       TEXT NOT NULL REFERENCES sessions (id),
    run_key          TEXT NOT NULL,
    role             TEXT NOT NULL,
    device           TEXT NOT NULL,
    requests         INTEGER NOT NULL,
    errors           INTEGER NOT NULL,
    timeouts         INTEGER NOT NULL,
    retries          INTEGER NOT NULL,
    reconnects       INTEGER NOT NULL,
    frames_lost      INTEGER NOT NULL,
    frames_duplicate INTEGER NOT NULL,
    frames_late      INTEGER NOT NULL,
    garbage          INTEGER NOT NULL,
    bad_checksums    INTEGER NOT NULL,
    last_error       TEXT NOT NULL
, chain_seq INTEGER, chain_hash TEXT);
INSERT INTO device_stats VALUES(1,'v4','r0','turntable','table',12,0,0,0,0,0,0,0,0,0,'',10,'626c0912cf8a9b136d50ff725eac17985b37270d8529883c126713e2c1fdbc1c');
CREATE TABLE IF NOT EXISTS "events" (
    id             INTEGER PRIMARY KEY,
    session_id     TEXT NOT NULL REFERENCES sessions (id),
    seq            INTEGER NOT NULL CHECK (seq >= 1),
    kind           TEXT NOT NULL CHECK (kind IN ('start', 'step', 'pause', 'suspend', 'resume',
                       'fault', 'prompt', 'confirm', 'abort', 'finish', 'broken', 'override',
                       'issue', 'reanalyse')),
    reason         TEXT NOT NULL DEFAULT '',
    station_time_s REAL,
    wall_time      TEXT NOT NULL,
    chain_seq      INTEGER,
    chain_hash     TEXT,
    UNIQUE (session_id, seq)
);
INSERT INTO events VALUES(1,'v4',1,'start','',0.0,'2026-12-24T15:12:45.747Z',1,'cc64521224068391be9bb2862d9f5e4508ed33782a9c9bb769456222303bf602');
INSERT INTO events VALUES(2,'v4',2,'fault','turntable lost',NULL,'2026-12-24T15:12:45.806Z',4,'fd9312c2c91e29f05e6ff932c261c1b5fb44b5f7a170f051d879848cc8114b2b');
INSERT INTO events VALUES(3,'v4',3,'resume','redo run r0',NULL,'2026-12-24T15:12:45.815Z',5,'bed62e1adb308ae7c3b20ccbfedcfa48cd1090ffd504f824fd70da089ac14ddc');
INSERT INTO events VALUES(4,'v4',4,'finish','all runs committed',60.0,'2026-12-24T15:12:45.839Z',13,'a8326b6f54329e11dd3054349b3999b4f83dff8f17cc7dc7b5da1698f4d208ee');
CREATE TABLE issued_certificates (
    serial             INTEGER PRIMARY KEY CHECK (serial >= 1),
    number             TEXT NOT NULL UNIQUE,
    session_id         TEXT NOT NULL REFERENCES sessions (id),
    signatory          TEXT NOT NULL,
    signatory_function TEXT NOT NULL,
    issued_by          TEXT NOT NULL,
    issued_at          TEXT NOT NULL,
    replaces           TEXT NOT NULL DEFAULT '',
    correction         TEXT NOT NULL CHECK (correction IN ('', 'amendment', 'substitution')),
    reason             TEXT NOT NULL DEFAULT '',
    pdf                BLOB NOT NULL,
    xml                TEXT NOT NULL DEFAULT '',
    chain_seq          INTEGER,
    chain_hash         TEXT
);
CREATE TABLE chain_discarded (
    session_id   TEXT NOT NULL REFERENCES sessions (id),
    chain_seq    INTEGER NOT NULL,
    table_name   TEXT NOT NULL,
    row_id       INTEGER NOT NULL,
    chain_hash   TEXT NOT NULL,
    discarded_at TEXT NOT NULL,
    PRIMARY KEY (session_id, chain_seq)
);
INSERT INTO chain_discarded VALUES('v4',2,'readings',1,'0db7aed77b007f186e3e46d6ddac22c45296ce73ed24aed68fb19055ea8f54e2','2026-12-24T15:12:45.814Z');
INSERT INTO chain_discarded VALUES('v4',3,'readings',2,'c9f00291c2caeb4147cdc6922b2ceabfa8dbb1c38800f6ff3ac2d1d8259e1f43','2026-12-24T15:12:45.814Z');
CREATE INDEX readings_by_run ON readings (session_id, run_key);
CREATE INDEX device_stats_by_session ON device_stats (session_id, id);
CREATE INDEX flags_by_session ON flags (session_id, id);
CREATE INDEX issued_by_session ON issued_certificates (session_id, serial);
COMMIT;
PRAGMA user_version = 4;
