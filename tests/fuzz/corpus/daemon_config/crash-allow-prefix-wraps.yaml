socket: /run/g.sock
database: /var/lib/g/journal.sqlite
stations: /etc/g/stations
procedures: /usr/share/g/procedures
http:
  listen: 0.0.0.0:8470
  allow: [0.0.0.0/4294967296, "::/4294967424"]
