#!/usr/bin/python3
"""An independent device peer for gyrocal, written from the README's documented contract only
(its sections "Protocols" and "Trigger contract", now docs/protocols.md and docs/devices.md;
config/protocols/*.yaml).

One process hosts a minimal device per documented protocol, all sharing one physics model:

  * a turntable behind Modbus TCP on 127.0.0.1 (holding registers of
    config/protocols/turntable-modbus.yaml, function codes 3, 6, 16 and 23, command 9 latch);
  * the same turntable behind the ASCII line protocol on a pseudo-terminal;
  * a gyro DAQ behind the framed serial protocol on a pseudo-terminal (CRC-16/CCITT-FALSE);
  * the same gyro DAQ as CAN frames (struct can_frame, 16 bytes a datagram) on an
    AF_UNIX SOCK_SEQPACKET socket path (the peer listens, a driver connects);
  * with --turntable pi-gcs2 or smc100, the same table behind a vendor's controller, written
    from the vendor's public documentation (tests/peers/VENDORS.md): PI's GCS 2.0 over TCP
    and a pty (peer_pi_gcs2.py) or a Newport SMC100 on a pty (peer_smc100.py), with the
    --vendor-* faults (peer_vendor.py); the table then has no latch.

Where the documentation answers a protocol question (the status word, result codes, addresses and
functions, STA's pointing by name, acknowledgements) the peer follows it as of the merge of
main with the serial reconnect (415e8f8).

Physics: the table angle follows a trapezoidal profile (rate and acceleration limits); the gyro
senses the table's physical angle (plus an optional constant Earth-rate term) and its counter is
counter_start + round(K_true * angle_deg), wrapped to 16 or 32 bits. The DAQ's angle output is
counts / k_nominal since its last zero, in nano-degrees.

The code is split by concern, each module under 1,000 lines: peer_common.py (the clock, the
log, the pty link), peer_physics.py (Table, Gyro), peer_turntable.py (Modbus TCP, the line
protocol), peer_gyro.py (the serial and CAN DAQ); this file holds the options and main().

Faults of real links, by option (issue 24; each checked by peer_self_test.py with clients of
its own): --line-hangup-on CMD[:N] (a hang-up after the request was executed, or lost with
--line-hangup-lost), --line-no-tgt, --can-stream-hz N (a DAQ streaming unasked from power-on,
losing frames on a full receiver queue), --can-stream-every-connect, --can-stop-unanswered,
--serial-stream-hz N (the serial DAQ's unasked stream, overrunning an unread line),
--modbus-latency-ms N (a serial table behind a TCP gateway), --modbus-no-fc23,
--table-latch-input (the DAQ's trigger latches the table too), --modbus-no-fifo,
--in-position-bounce (the in-position flag set 50 ms, cleared, set for good 300 ms later),
--modbus-outage T:D[:refuse|silent] and --can-outage T:D (a link dead for D s).

It prints one JSON line with its endpoints on standard output, then serves until SIGTERM or
SIGINT (exit 0). The pty endpoints ("line", "serial_gyro", listed in "stable_symlinks") are
symlinks to the current /dev/pts/N: a hang-up closes that pty and removes the link (as a pulled
adapter's device node goes), and the link is made again to a new pty, already raw, when the
device comes back, so a driver reopens the same path. Stdlib
only.
"""

import argparse
import json
import os
import signal
import sys
import threading
import time

from peer_common import T0, log
from peer_gyro import CanGyro, SerialGyro
from peer_physics import Gyro, Table
from peer_pi_gcs2 import PiGcs2
from peer_smc100 import Smc100
from peer_turntable import LineTable, ModbusTable


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dir", required=True, help="folder for the pty symlinks and CAN socket")
    ap.add_argument("--modbus-port", type=int, default=0, help="0: ephemeral")
    ap.add_argument("--max-rate", type=float, default=300.0, help="deg/s")
    ap.add_argument("--accel", type=float, default=120.0, help="deg/s^2")
    ap.add_argument("--k-true", type=float, default=2768.5, help="true counts/deg")
    ap.add_argument("--k-nominal", type=float, default=2768.0,
                    help="the DAQ's configured counts/deg (its angle output)")
    ap.add_argument("--counter-bits", type=int, choices=(16, 32), default=32)
    ap.add_argument("--counter-start", type=int, default=0)
    ap.add_argument("--earth-rate-deg-h", type=float, default=0.0,
                    help="constant rate added to the sensed angle")
    ap.add_argument("--drop-latched", type=int, default=0, metavar="N",
                    help="drop the Nth latched sample (1-based, either gyro link)")
    ap.add_argument("--bad-crc", type=int, default=0, metavar="N",
                    help="corrupt the CRC of the Nth latched serial sample frame")
    ap.add_argument("--can-seq-mismatch", type=int, default=0, metavar="N",
                    help="give CAN frames A and B different sequence numbers at trigger N")
    ap.add_argument("--gyro-fault-from", type=int, default=0, metavar="N",
                    help="set the gyro fault bit 0x80 from latched sample N on")
    ap.add_argument("--table-fault-pos", type=int, default=0, metavar="N",
                    help="line table: status carries fault and e-stop (0x18) from POS? #N on")
    ap.add_argument("--table-fault-scope", choices=("pos", "all"), default="pos",
                    help="pos: only the POS? replies carry the bits (the table moves on); "
                         "all: the table is faulted (fault code 1) from then on")
    ap.add_argument("--modbus-latch-fault", type=int, default=0, metavar="N",
                    help="Modbus table: status (register 0) carries 0x18 from the Nth latch "
                         "command (9) on")
    ap.add_argument("--modbus-latency-ms", type=float, default=0.0, metavar="N",
                    help="Modbus TCP: answer every request N ms after it arrives, one at a "
                         "time over all connections (a serial table behind a gateway); the "
                         "table acts on it after N/2 ms")
    ap.add_argument("--in-position-bounce", action="store_true",
                    help="after every move the in-position flag is set for 50 ms, cleared, "
                         "and set for good 300 ms later; the angle is 1 arcsec past the "
                         "target until then (moving stays 0: the profile has ended)")
    ap.add_argument("--modbus-outage", metavar="T:D[:KIND]",
                    help="Modbus TCP: the link dies T s after the first request, for D s; "
                         "KIND refuse (default: connections closed, connects refused) or "
                         "silent (a pulled cable: requests answered only once it is back)")
    ap.add_argument("--table-latch-input", action="store_true",
                    help="the DAQ's trigger input is wired to the table's latch input too: "
                         "every trigger the DAQ receives latches the table, into its latch "
                         "FIFO (docs/protocols.md \"The latch FIFO\"; latch: hardware)")
    ap.add_argument("--modbus-no-fifo", action="store_true",
                    help="Modbus table: no latch FIFO (registers end at 112: exception 02 at "
                         "113), the single-latch registers only")
    ap.add_argument("--modbus-no-fc23", action="store_true",
                    help="Modbus: a controller without function 23 (answers exception 01)")
    ap.add_argument("--line-hangup", metavar="T:D",
                    help="close the line pty T s after its first byte, reopen after D s")
    ap.add_argument("--line-hangup-on", metavar="CMD[:N]", action="append",
                    help="line table: execute the Nth request CMD (1st by default; TRG, MVR, "
                         "...), then hang up before its reply; back at the same symlink after "
                         "--line-hangup-down-s; may be given more than once")
    ap.add_argument("--line-hangup-lost", action="store_true",
                    help="with --line-hangup-on: the request is lost with the line (not "
                         "executed) instead of executed and unanswered")
    ap.add_argument("--line-no-tgt", action="store_true",
                    help="line table: an older controller without TGT? (answers ERR 4)")
    ap.add_argument("--line-hangup-down-s", type=float, default=1.0, metavar="S",
                    help="how long the --line-hangup-on hang-up lasts (1 s)")
    ap.add_argument("--serial-gyro-hangup", metavar="T:D",
                    help="close the serial gyro pty T s after its first byte, reopen after D s")
    ap.add_argument("--serial-stream-hz", type=int, default=0, metavar="N",
                    help="serial gyro: stream samples unasked at N Hz from the peer's start "
                         "(a DAQ after power-on) until a stream stop (0x13); what the pty "
                         "cannot take is lost, a frame possibly cut short")
    ap.add_argument("--can-stream-hz", type=int, default=0, metavar="N",
                    help="CAN: stream samples unasked at N Hz from the first connection on "
                         "(as a DAQ does after power-on) until a stream stop (command 3); "
                         "frames that find the receiver's queue full are lost (the queue is "
                         "the client socket's send buffer: 278 frames at the default 212992 "
                         "bytes on this kernel; --can-sndbuf sets it)")
    ap.add_argument("--can-stream-every-connect", action="store_true",
                    help="with --can-stream-hz: the DAQ restarts its stream at every connect "
                         "(powered through the host's adapter), not only at the first")
    ap.add_argument("--can-stop-unanswered", action="store_true",
                    help="CAN: a stream stop (command 3) stops the stream but is not answered "
                         "(an older DAQ firmware); status (4) is still answered")
    ap.add_argument("--can-outage", metavar="T:D",
                    help="CAN: T s after the first connect every client is closed and "
                         "connects are refused for D s (the adapter pulled)")
    ap.add_argument("--can-blocking", action="store_true",
                    help="CAN: block on a full receiver queue instead of losing the frame")
    ap.add_argument("--can-sndbuf", type=int, default=0, metavar="BYTES",
                    help="CAN: the send buffer of a client's socket (default: the system's)")
    ap.add_argument("--no-trigger-ack", action="store_true",
                    help="serial gyro: answer a trigger (0x11) with its sample only, no 0x20 ack")
    # Vendor controllers (tests/peers/VENDORS.md): the same table behind PI's GCS 2.0 or a
    # Newport SMC100, beside the project's own protocols.
    ap.add_argument("--turntable", choices=("pi-gcs2", "smc100"),
                    help="also serve the table as a vendor's controller: pi-gcs2 (TCP and a "
                         "pty) or smc100 (a pty); the table then has no latch")
    ap.add_argument("--pi-port", type=int, default=0,
                    help="pi-gcs2: TCP port on 127.0.0.1 (0: ephemeral; PI uses 50000)")
    ap.add_argument("--pi-axis", default="1", help="pi-gcs2: the axis identifier (1)")
    ap.add_argument("--vendor-travel-deg", type=float, default=3600.0, metavar="DEG",
                    help="the travel limits +-DEG (PI TMN?/TMX?, SMC100 SL/SR)")
    ap.add_argument("--vendor-drop-reply", type=int, default=0, metavar="N",
                    help="vendor controller: the N-th reply is lost (the request executed)")
    ap.add_argument("--vendor-latency-ms", type=float, default=0.0, metavar="N",
                    help="vendor controller: each request executed and answered N ms late")
    ap.add_argument("--vendor-garbage", type=int, default=0, metavar="N",
                    help="vendor controller: N bytes of line noise before one reply")
    ap.add_argument("--vendor-garbage-reply", type=int, default=1, metavar="K",
                    help="with --vendor-garbage: before the K-th reply (1st)")
    ap.add_argument("--vendor-following-error-at-move", type=int, default=0, metavar="N",
                    help="vendor controller: the N-th move stops half way with the "
                         "controller's following error (PI: servo off, error 1024; SMC100: "
                         "positioner error 0020, state 3D)")
    ap.add_argument("--vendor-hangup-on", metavar="CMD[:N]",
                    help="vendor controller: execute the N-th request CMD (MOV, POS?, PA, "
                         "TS, ...; 1st by default), then drop the link before its reply")
    ap.add_argument("--vendor-hangup-down-s", type=float, default=1.0, metavar="S",
                    help="how long the --vendor-hangup-on hang-up lasts (1 s)")
    ap.add_argument("--trace", action="store_true", help="log every frame received")
    args = ap.parse_args()

    os.makedirs(args.dir, exist_ok=True)
    table = Table(args.max_rate, args.accel, args.in_position_bounce,
                  latch=args.turntable is None)
    gyro = Gyro(table, args)
    mb = ModbusTable(table, args)
    line = LineTable(table, args, os.path.join(args.dir, "line"))
    sg = SerialGyro(gyro, args, os.path.join(args.dir, "serial_gyro"))
    can = CanGyro(gyro, args, os.path.join(args.dir, "can.sock"))
    vendor = {}
    stable = ["line", "serial_gyro"]
    if args.turntable == "pi-gcs2":
        pi = PiGcs2(table, args, os.path.join(args.dir, "pi_gcs2_pty"))
        vendor = {"pi_gcs2": "127.0.0.1:%d" % pi.tcp.port, "pi_gcs2_port": pi.tcp.port,
                  "pi_gcs2_pty": pi.pty.link}
        stable.append("pi_gcs2_pty")
    elif args.turntable == "smc100":
        smc = Smc100(table, args, os.path.join(args.dir, "smc100"))
        vendor = {"smc100": smc.pty.link}
        stable.append("smc100")

    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    print(json.dumps({"modbus_tcp": "127.0.0.1:%d" % mb.port, "modbus_port": mb.port,
                      "line": line.pty.link, "serial_gyro": sg.pty.link, "can": can.path,
                      "pid": os.getpid(), **vendor,
                      # "line", "serial_gyro" (and a vendor's pty) are symlinks, stable across
                      # hang-ups: each hang-up closes the pty and removes the link until a new
                      # pty is ready.
                      "stable_symlinks": stable,
                      # The log's times are seconds since t0_monotonic (CLOCK_MONOTONIC, one
                      # clock for every process here) or, on the wall clock, since t0_unix.
                      "t0_monotonic": T0, "t0_unix": time.time() - (time.monotonic() - T0)}),
          flush=True)
    while not stop.wait(0.2):
        pass
    log("modbus requests by function: %s" % " ".join(
        "%02d:%d" % kv for kv in sorted(mb.requests.items())))
    log("stopping: modbus reads %d, line POS? %d, latched samples %d, CAN frames sent %d, "
        "lost to a full receiver queue %d" % (mb.reads, line.pos_queries, gyro.latched,
                                               can.sent, can.overflows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
