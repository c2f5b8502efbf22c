#!/usr/bin/env python3
"""Writes the binary seed inputs of tests/fuzz/corpus/ from docs/protocols.md's sections and
the unit tests' byte vectors, so each seed says what it holds. Run from anywhere; it rewrites
only the files it names. The text seeds (requests, YAML, CSV) are plain files next to them."""

import binascii
import pathlib
import struct

CORPUS = pathlib.Path(__file__).resolve().parent / "corpus"
ROOT = CORPUS.parents[2]


def write(name, data):
    path = CORPUS / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data.encode() if isinstance(data, str) else data)


# ---- line_assembler: byte 0 picks the limit (bit 7 set: 64 KiB; else 1 + its low 5 bits)
write("line_assembler/two-requests.bin",
      b"\x80" + b'{"id":1,"verb":"list"}\n{"id":2,"verb":"status"}\r\n')
write("line_assembler/partial.bin", b"\x80" + b'{"a":1}\n{"b"')
# line_assembler_test.cpp: blank lines, CRLF, a '\r' whose '\n' has not come yet
write("line_assembler/blank-and-crlf.bin", b"\x80" + b"\n\n  \t\r\nlist\r\n\r\nx\r")
write("line_assembler/limit-8.bin", b"\x07" + b"12345678\n12345678\r\n123456789\nok\n")
write("line_assembler/oversized-then-ok.bin", b"\x03" + b"123456789more and moretail\nnext\n")


# ---- can_frame: 16-byte struct can_frame records (docs/protocols.md "Gyro DAQ on CAN")
def can(can_id, data, length=None):
    data = bytes(data)
    n = len(data) if length is None else length
    return struct.pack("<IBBBB", can_id, n, 0, 0, 0) + data.ljust(8, b"\0")


def can_sample(counter, seq, status, trigger, angle_ndeg):
    a = can(0x181, struct.pack("<IBBH", counter, seq, status, trigger))
    b = can(0x281, (angle_ndeg & ((1 << 56) - 1)).to_bytes(7, "little") + bytes([seq]))
    return a + b


write("can_frame/sample-pair.bin", can_sample(0x12345678, 0x2A, 0x01, 0xBEEF, 360_000_000_000))
write("can_frame/negative-angle-pair.bin", can_sample(0xFFFF, 0x07, 0x81, 0x0001, -1_500_000_000))
write("can_frame/commands.bin",
      can(0x080, struct.pack("<H", 0x1234))              # SYNC, trigger id 0x1234
      + can(0x601, [0x01]) + can(0x601, [0x02, 100, 0])  # zero, stream start 100 Hz
      + can(0x601, [0x03]) + can(0x601, [0x04])          # stream stop, status
      + can(0x581, [0x02, 0x00]) + can(0x701, [0x02]))   # reply ok, heartbeat streaming
# can_frame_test.cpp: an extended id, a remote request; then a length of 9
write("can_frame/eff-rtr-badlen.bin",
      can(0x80000000 | 0x12345678, range(1, 9))
      + can(0x40000000 | 0x7FF, [0xDE, 0xAD, 0xBE, 0xEF, 0x42])
      + can(0x181, range(8), length=9))
write("can_frame/short-tail.bin", can(0x701, [0x80]) + b"\x81\x01\x00\x00\x08")


# ---- serial_gyro: A5 5A type len payload crc16 (docs/protocols.md "Gyro DAQ on serial")
def frame(frame_type, payload=b""):
    body = bytes([frame_type, len(payload)]) + bytes(payload)
    return b"\xA5\x5A" + body + struct.pack("<H", binascii.crc_hqx(body, 0xFFFF))


def serial_sample(counter, seq, status, trigger, angle_ndeg):
    return frame(0x01, struct.pack("<IHBHq", counter, seq, status, trigger, angle_ndeg))


golden = serial_sample(0x12345678, 0x0102, 0x03, 0xBEEF, 360_000_000_000)
# The same bytes as serial_gyro_test.cpp's golden frames.
assert frame(0x10) == bytes([0xA5, 0x5A, 0x10, 0x00, 0x7C, 0x1E])
assert frame(0x11, b"\x34\x12") == bytes([0xA5, 0x5A, 0x11, 0x02, 0x34, 0x12, 0x91, 0x7C])
assert golden[-2:] == bytes([0xDF, 0x3B])
write("serial_gyro/commands.bin",
      frame(0x10) + frame(0x11, b"\x34\x12") + frame(0x12, b"\x64\x00") + frame(0x13)
      + frame(0x20, b"\x10\x00"))
write("serial_gyro/golden-sample.bin", golden)
write("serial_gyro/negative-sample.bin", serial_sample(7, 0xFFFF, 0x81, 0, -1_500_000_000))
bad_crc = bytearray(golden)
bad_crc[-1] ^= 0xFF
write("serial_gyro/garbage-badcrc-resync.bin",
      b"\x00\xA5\x13\xA5" + bytes(bad_crc) + b"\xA5" + frame(0x11, b"\x01\x00") + b"\xA5\x5A\x01")


# ---- line_protocol: byte 0 picks the line limit (bit 7 set: 256; else 1 + its low 4 bits);
# then lines <payload>*XX\r\n (docs/protocols.md "Turntable line protocol")
def line(payload):
    checksum = 0
    for c in payload.encode():
        checksum ^= c
    return f"{payload}*{checksum:02X}\r\n"


assert line("POS?") == "POS?*73\r\n"  # line_protocol_test.cpp
requests = ["IDN?", "POS?", "STA?", "MOV 90.000000 60.000000", "MVR -45.5 10", "SPN 60", "STP",
            "PNT north", "TRG 17", "LAT?"]
replies = ["IDN gyrocal-sim turntable", "POS 90.000000000 60.000000 0005 12.500000",
           "STA 0001 0 up", "OK MOV", "OK TRG 17", "LAT 17 90.000000000 12.500000",
           "ERR 4 unknown command 'FOO'", "ERR 1 no position latched yet"]
write("line_protocol/requests.txt", b"\x80" + "".join(map(line, requests)).encode())
write("line_protocol/replies.txt", b"\x80" + "".join(map(line, replies)).encode())
# line_protocol_test.cpp: a bare '\n', lowercase hex, a bad checksum, a tab, a high byte
write("line_protocol/odd-lines.txt",
      b"\x80" + b"J*4a\nPOS?*72\r\nPO\tS*45\r\n\x80*80\r\n*00\r\nA*B*41\r\n")
write("line_protocol/short-limit.txt",
      b"\x05" + (line("OK") + line("POS?")).encode() + b"0123456789ABCDEF\r\nOK*04\r\n")


# ---- register_map: a map's YAML, then "\n...\n" and registers, two big-endian bytes each
def image(words):
    return b"".join(struct.pack(">H", w) for w in words)


def float64_words(v):
    return list(struct.unpack(">4H", struct.pack(">d", v)))


def float32_words(v):
    return list(struct.unpack(">2H", struct.pack(">f", v)))


protocols = ROOT / "config" / "protocols"
env = (protocols / "env-modbus.yaml").read_bytes()
# 21.50 degC = 2150 × 0.01; 45.00 %RH = 4500 × 0.01; status 0
write("register_map/env-image.bin", env.rstrip(b"\n") + b"\n...\n" + image([2150, 4500, 0]))
# A turntable at 90 deg, 60 deg/s: status ready|moving (0x0003), no fault, then the float64s
# and, at 35, position_mdeg = 90000 as an int32.
table = (protocols / "turntable-modbus.yaml").read_bytes()
words = [0x0003, 0] + float64_words(90.0) + float64_words(60.0) + float64_words(90.0)
words += [1, 0, 7, 0, 42] + float64_words(45.0) + float64_words(12.5) + float64_words(13.0)
words += float32_words(300.0) + float32_words(120.0) + [0x0001, 0x5F90]
write("register_map/turntable-image.bin", table.rstrip(b"\n") + b"\n...\n" + image(words))
