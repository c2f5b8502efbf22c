# CAN layout of the gyro data-acquisition module: the standard (11-bit) id of each frame and
# the width of its pulse counter. Read by the CAN gyro driver and by the simulated DAQ, so
# both agree; gyrocal::protocol::load_gyro_can_layout checks it. Every key is optional and
# these are the defaults. Ids must be distinct and at most 0x7FF.
sample_id: 0x181      # DAQ -> host, frame A: counter, sequence, status, trigger id
angle_id: 0x281       # DAQ -> host, frame B: angle in nano-degrees (56-bit), sequence
sync_id: 0x080        # host -> DAQ: trigger carrying a 16-bit trigger id
command_id: 0x601     # host -> DAQ: zero, stream start/stop, status request
reply_id: 0x581       # DAQ -> host: command code echoed, result
heartbeat_id: 0x701   # DAQ -> host: status bits
counter_bits: 32      # 16 or 32, the DAQ's own width: a 16-bit DAQ sends 0 in bytes 2..3
