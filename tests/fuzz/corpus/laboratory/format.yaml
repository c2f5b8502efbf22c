laboratory: { name: L, certificate_number: "{serial:9}/{year}{year}" }
signatories: []
