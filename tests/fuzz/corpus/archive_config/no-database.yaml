journals: []
