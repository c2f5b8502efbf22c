# config/gyrocald.yaml.in's example
on: [suspended, resumed, fault, broken, finished, prompt, stall]
prompt_after_min: 10
stall_after_min: 15
per_minute: 5
webhooks:
  - { url: http://127.0.0.1:9000/hook, timeout_s: 5 }
commands:
  - { run: [/usr/local/bin/page-oncall, --quiet], timeout_s: 10 }
