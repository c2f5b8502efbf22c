station: { id: x }
