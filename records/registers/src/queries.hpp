#pragma once
// The registers' SQL (docs/records.md "The registers"), over the archive's tables
// (archive/migrations). Each is prepared once per connection; an empty text parameter does
// not filter (NULLIF(..., '')). Private to the registers library.

namespace gyrocal::records {

struct Query {
    const char* name;
    const char* sql;
};

// A certificate's versions: a correction names the number it replaces (17025 7.8.8), so the
// versions of one certificate are the chain from the first issued (replaces = '') on, within
// one station. A certificate's version is 1 + the links walked back from it to the first; the
// walk starts from the certificates the filters chose only, along issued_by_number and
// records_by_replaces (migration 002), so a register never numbers every certificate of the
// laboratory to answer for one.
inline constexpr Query kCertificates{
    "records_certificates",
    "WITH RECURSIVE picked AS ("
    "  SELECT c.station_id, c.journal_id, c.session_id, c.number, c.replaces, c.correction,"
    "    c.issued_at, c.signatory, s.instrument_model, s.instrument_serial, s.customer_name"
    "  FROM issued_certificates c"
    "    JOIN sessions s ON s.station_id = c.station_id AND s.journal_id = c.journal_id"
    "      AND s.id = c.session_id"
    "  WHERE ($1 = '' OR c.number = $1) AND ($2 = '' OR s.instrument_serial = $2)"
    "    AND ($3 = '' OR strpos(lower(s.customer_name), lower($3)) > 0)"
    "    AND ($4 = '' OR left(c.issued_at, 10) >= $4)"
    "    AND ($5 = '' OR left(c.issued_at, 10) <= $5)"
    "    AND ($6 = '' OR c.station_id = $6)"
    "), back (station_id, start, replaces, links) AS ("
    "  SELECT station_id, number, replaces, 0 FROM picked"
    "  UNION ALL"
    "  SELECT b.station_id, b.start, c.replaces, b.links + 1"
    "  FROM back b JOIN issued_certificates c"
    "    ON c.station_id = b.station_id AND c.number = b.replaces"
    "  WHERE b.replaces <> '' AND b.links < 1000"
    "), versions AS ("
    "  SELECT station_id, start, 1 + max(links) AS version FROM back GROUP BY station_id, start"
    ") "
    "SELECT p.station_id AS station, p.session_id AS session, p.number, v.version, p.replaces,"
    "  coalesce((SELECT min(r.number) FROM issued_certificates r"
    "            WHERE r.station_id = p.station_id AND r.replaces = p.number), '') AS replaced_by,"
    "  p.correction, p.issued_at, p.signatory, p.instrument_model, p.instrument_serial,"
    "  p.customer_name AS customer "
    "FROM picked p JOIN versions v ON v.station_id = p.station_id AND v.start = p.number "
    "ORDER BY p.issued_at, p.number, p.station_id"};

// $1 the number, $2 the version wanted (0: that number's own), $3 true for the DCC, $4 the
// station ('' any). Back from $1 to the first issued, then forward to the version asked.
inline constexpr Query kDocument{
    "records_document",
    "WITH RECURSIVE me AS ("
    "  SELECT station_id, number FROM issued_certificates"
    "  WHERE number = $1 AND ($4 = '' OR station_id = $4)"
    "  ORDER BY station_id LIMIT 1"
    "), back (station_id, number, replaces) AS ("
    "  SELECT c.station_id, c.number, c.replaces FROM issued_certificates c JOIN me"
    "    ON c.station_id = me.station_id AND c.number = me.number"
    "  UNION ALL"
    "  SELECT c.station_id, c.number, c.replaces FROM back b JOIN issued_certificates c"
    "    ON c.station_id = b.station_id AND c.number = b.replaces"
    "  WHERE b.replaces <> ''"
    "), forth (station_id, number, version) AS ("
    "  SELECT station_id, number, 1 FROM back WHERE replaces = ''"
    "  UNION ALL"
    "  SELECT c.station_id, c.number, f.version + 1 FROM forth f JOIN issued_certificates c"
    "    ON c.station_id = f.station_id AND c.replaces = f.number"
    "  WHERE f.version < 1000"
    ") "
    "SELECT CASE WHEN $3::boolean THEN convert_to(c.xml, 'UTF8') ELSE c.pdf END "
    "FROM issued_certificates c JOIN me ON c.station_id = me.station_id "
    "WHERE CASE WHEN $2::int = 0 THEN c.number = me.number"
    "      ELSE c.number = (SELECT min(number) FROM forth WHERE version = $2::int) END "
    "LIMIT 1"};

// Appendix B's items in the archived result value (results.json "items": id, value, U).
inline constexpr Query kInstrument{
    "records_instrument",
    "WITH cal AS ("
    "  SELECT s.station_id, s.journal_id, s.id AS session_id, r.results_json::jsonb AS j"
    "  FROM sessions s JOIN results r"
    "    ON r.station_id = s.station_id AND r.journal_id = s.journal_id AND r.session_id = s.id"
    "  WHERE s.instrument_serial = $1"
    "), current_cert AS ("
    "  SELECT DISTINCT ON (c.station_id, c.journal_id, c.session_id) c.station_id,"
    "    c.journal_id, c.session_id, c.number"
    "  FROM issued_certificates c JOIN cal"
    "    ON cal.station_id = c.station_id AND cal.journal_id = c.journal_id"
    "    AND cal.session_id = c.session_id"
    "  ORDER BY c.station_id, c.journal_id, c.session_id, c.issued_at DESC, c.number DESC"
    ") "
    "SELECT cal.station_id AS station, cal.session_id AS session,"
    "  cal.j #>> '{session,date}' AS date, coalesce(cc.number, '') AS number,"
    "  (jsonb_path_query_first(cal.j, '$.items[*] ? (@.id == \"K\")') ->> 'value')::float8 AS k,"
    "  (jsonb_path_query_first(cal.j, '$.items[*] ? (@.id == \"K\")') ->> 'U')::float8 AS k_u,"
    "  (jsonb_path_query_first(cal.j, '$.items[*] ? (@.id == \"E\")') ->> 'value')::float8 AS e,"
    "  (jsonb_path_query_first(cal.j, '$.items[*] ? (@.id == \"E\")') ->> 'U')::float8 AS e_u,"
    "  (jsonb_path_query_first(cal.j, '$.items[*] ? (@.id == \"R\")') ->> 'value')::float8 AS r,"
    "  (jsonb_path_query_first(cal.j, '$.items[*] ? (@.id == \"R\")') ->> 'U')::float8 AS r_u "
    "FROM cal LEFT JOIN current_cert cc"
    "  ON cc.station_id = cal.station_id AND cc.journal_id = cal.journal_id"
    "    AND cc.session_id = cal.session_id "
    "ORDER BY date, cal.station_id, cal.session_id"};

// A station's standards are those its newest session lists.
inline constexpr Query kStandards{
    "records_standards",
    "WITH newest AS ("
    "  SELECT DISTINCT ON (station_id) station_id, journal_id, id FROM sessions"
    "  ORDER BY station_id, created_at DESC, id DESC"
    ") "
    "SELECT st.station_id AS station, st.role, st.serial, st.manufacturer, st.model,"
    "  st.certificate, st.calibrated_by, coalesce(st.due::text, '') AS due "
    "FROM standards st JOIN newest n"
    "  ON n.station_id = st.station_id AND n.journal_id = st.journal_id AND n.id = st.session_id "
    "WHERE NULLIF($1, '') IS NULL OR st.due < NULLIF($1, '')::date "
    "ORDER BY st.due NULLS LAST, st.station_id, st.role"};

// The recall question (issue 26): every certificate whose session used the standard.
inline constexpr Query kUsedBy{
    "records_used_by",
    "SELECT st.station_id AS station, st.session_id AS session, st.role, c.number, c.issued_at,"
    "  s.instrument_serial, s.customer_name AS customer "
    "FROM standards st"
    "  JOIN sessions s ON s.station_id = st.station_id AND s.journal_id = st.journal_id"
    "    AND s.id = st.session_id"
    "  JOIN issued_certificates c"
    "    ON c.station_id = st.station_id AND c.journal_id = st.journal_id"
    "    AND c.session_id = st.session_id "
    "WHERE st.serial = $1 AND ($2 = '' OR left(c.issued_at, 10) >= $2) "
    "ORDER BY c.issued_at, c.number, st.station_id"};

// The sessions the archiver refused and why (migration 003), newest refusal first: what an
// operator looks at when a station's certificates are missing from the other registers. A
// refusal is over once the session is in the archive (its journal listed under its own
// station): the archiver deletes the row when it copies the session, and a session copied
// before a wrong entry refused it is left out here.
inline constexpr Query kRefused{
    "records_refused",
    "SELECT f.station_id AS station, f.journal_id AS journal, f.session_id AS session,"
    "  f.journal_path, f.stated_station, f.reason,"
    "  to_char(f.first_refused_at AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS\"Z\"')"
    "    AS first_at,"
    "  to_char(f.last_refused_at AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS\"Z\"')"
    "    AS last_at "
    "FROM refused_sessions f "
    "WHERE NOT EXISTS (SELECT 1 FROM sessions s"
    "                  WHERE s.journal_id = f.journal_id AND s.id = f.session_id) "
    "ORDER BY f.last_refused_at DESC, f.station_id, f.session_id"};

// Prepared at open; kRefused on its first use instead, so the other registers still answer from
// an archive whose schema predates migration 003 (gyrocal-archive migrate not yet run).
inline constexpr Query kQueries[] = {kCertificates, kDocument, kInstrument, kStandards, kUsedBy};

}  // namespace gyrocal::records
