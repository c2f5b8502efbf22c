database: "service=gyrocal"
poll_ms: 250
journals:
  - { path: /var/lib/gyrocald/journal.sqlite, station: bay-2 }
  - path: other/journal.sqlite
    station: bay_3.b
