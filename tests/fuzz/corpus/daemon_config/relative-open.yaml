socket: s
database: d
stations: st
procedures: p
http: {listen: "0.0.0.0:8470", allow: [0.0.0.0/0, "::/0"]}
