# The section's content, as gyrocald.yaml's alerts: holds it (tests/unit/alerts/config_test.cpp).
on: [suspended, stall]
prompt_after_min: 2.5
stall_after_min: 30
per_minute: 3
webhooks:
  - { url: "http://127.0.0.1:9000/hook?x=1", timeout_s: 2 }
  - { url: "http://[::1]/h" }
  - { url: "http://alerts.lab" }
commands:
  - { run: [/usr/local/bin/page-oncall, --quiet], timeout_s: 20 }
