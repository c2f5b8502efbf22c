laboratory:
  name: ""
  adress: typo
  certificate_number: "GC-{year}-{serial:0}-{x}"
  traceability: [a, b]
signatories:
  - { name: Li Wei }
  - { name: Li Wei, function: twice }
  - not a mapping
  - { function: no name }
