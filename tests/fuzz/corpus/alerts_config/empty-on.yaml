on: []
webhooks: {url: http://h/}
