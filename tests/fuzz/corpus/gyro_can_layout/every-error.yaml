sample_id: 0x800
sync_id: abc
counter_bits: 24
bitrate: 500000
reply_id: -1
heartbeat_id: 0x70G
