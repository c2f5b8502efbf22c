on: [suspended, suspended, lunch, [x]]
prompt_after_min: 0
per_minute: 61
colour: blue
webhooks:
  - { url: "https://relay.lab/hook" }
  - { url: "http://user:pw@relay.lab/" }
  - { url: "http://[::1" }
  - { url: "http://[::1]x" }
  - { url: "http://:80/" }
  - { url: "http://host:0/" }
  - { url: "http://host:123456/" }
  - { url: "ftp://host/" }
  - { url: "http://host/ x" }
  - { timeout_s: 999 }
  - not a mapping
commands:
  - { run: [page-oncall] }
  - { run: [] }
  - { run: "/bin/true" }
  - { run: [[/bin/true]] }
  - { run: [""] }
  - { timeout_s: 1 }
