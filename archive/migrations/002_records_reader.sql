-- Issue 26 items 2-3 (docs/records.md "Roles"): the registers (`gyrocal records`, the records
-- page) read as gyrocal_reader, which may SELECT and nothing else; only the archiver's role
-- (gyrocal_writer) writes. Tables a later migration adds are readable too.
GRANT USAGE ON SCHEMA public TO gyrocal_reader;
GRANT SELECT ON ALL TABLES IN SCHEMA public TO gyrocal_reader;
ALTER DEFAULT PRIVILEGES IN SCHEMA public GRANT SELECT ON TABLES TO gyrocal_reader;

-- The registers' walk along a certificate's versions (records/registers/src/queries.hpp):
-- which certificate replaces a number, within its station, and a number within its station.
CREATE INDEX records_by_replaces ON issued_certificates (station_id, replaces);
CREATE INDEX records_by_station_number ON issued_certificates (station_id, number);
