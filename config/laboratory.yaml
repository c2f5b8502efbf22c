# The laboratory that issues the certificates (docs/certificate.md "Laboratory file"; gyrocal-station(5)).
# gyrocald.yaml names it (laboratory: PATH); `gyrocal run --laboratory PATH` takes it too.
laboratory:
  name: gyrocal demonstration laboratory
  address: 1 Example Road, Example City
  accreditation: not accredited (demonstration)
  certificate_number: "GC-{year}-{serial:4}"
signatories:
  - { name: Li Wei, function: technical manager }
  - { name: Anna Schmidt, function: deputy technical manager }
