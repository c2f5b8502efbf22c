# The web console, the alerts and the laboratory (gyrocald.yaml(5)).
socket: /run/g.sock
database: /var/lib/g/journal.sqlite
stations: /etc/g/stations
procedures: /usr/share/g/procedures
laboratory: laboratory.yaml
station_key: keys/station.pem
dcc_key: /etc/g/dcc.pem
preflight_before_start: false
environment_sample_s: 30
http:
  listen: '[::1]:9443'
  tls: { cert: tls/c.pem, key: /k.pem }
  tokens: state/tokens.json
  allow: [127.0.0.0/8, 10.1.2.0/24, 'fd00::/8']
  max_connections: 10
  max_connections_per_client: 2
  max_connections_per_token: 3
  max_streams: 5
  max_streams_per_client: 2
  max_streams_per_token: 2
  reserved_connections: 1
  header_s: 5
  max_request_bytes: 4096
  max_header_fields: 20
  idle_s: 30
alerts:
  on: [suspended, resumed, fault, broken, finished, prompt, stall]
  prompt_after_min: 10
  stall_after_min: 15
  per_minute: 5
  webhooks:
    - { url: http://127.0.0.1:9000/hook, timeout_s: 5 }
  commands:
    - { run: [/usr/local/bin/page-oncall, --quiet], timeout_s: 10 }
