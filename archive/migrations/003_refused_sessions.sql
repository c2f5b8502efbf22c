-- The sessions the archiver refused (docs/archive.md "One station, one name"): a session whose
-- station file states another station.id than the archive.yaml entry of its journal is not
-- copied, and nothing else of it is written (no stations or journals row under the entry's
-- name either); this row says so instead, so `gyrocal records refused` and the records page
-- tell the laboratory why a station's certificates are missing, not only the archiver's log.
-- Not keyed to journals: nothing of the refused journal is in the archive. The row goes in the
-- transaction that copies the session, under whichever station, once archive.yaml is put right.
CREATE TABLE refused_sessions (
    station_id       text NOT NULL,  -- the station archive.yaml names the journal under
    journal_id       text NOT NULL,  -- journal_identity.uuid
    session_id       text NOT NULL,
    journal_path     text NOT NULL,  -- where the archiver read it
    stated_station   text NOT NULL,  -- the station.id the session's station file states
    reason           text NOT NULL,  -- as the archiver's log says it
    first_refused_at timestamptz NOT NULL DEFAULT now(),
    last_refused_at  timestamptz NOT NULL DEFAULT now(),
    PRIMARY KEY (station_id, journal_id, session_id)
);
CREATE INDEX refused_by_session ON refused_sessions (journal_id, session_id);
-- A refusal is listed until its session is in the archive under any station (queries.hpp).
CREATE INDEX sessions_by_journal_session ON sessions (journal_id, id);

-- Read by the registers (002's default privileges give gyrocal_reader SELECT), written by the
-- archiver.
GRANT SELECT, INSERT, UPDATE, DELETE ON refused_sessions TO gyrocal_writer;
GRANT SELECT ON refused_sessions TO gyrocal_reader;
