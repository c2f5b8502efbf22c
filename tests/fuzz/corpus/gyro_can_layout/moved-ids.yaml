sample_id: 0x185
angle_id: 645
counter_bits: 16
