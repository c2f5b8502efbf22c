database: "postgresql://user:secret@db/gyrocal?password=x"
poll_ms: 5000
colour: blue
journals:
  - {path: a, station: bay 2}
  - {path: ./a, station: ""}
  - [not, a, mapping]
  - {station: s, extra: 1}
  - {path: b}
