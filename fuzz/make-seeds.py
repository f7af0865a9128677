#!/usr/bin/env python3
"""Write the seed corpus of fuzz_sick_telegram: the fact sheet's telegram
vectors and a few measured-value streams (complete, partial, with
real-time indices, with garbage and a damaged copy in front)."""
import os
import sys

def crc16(buf):
    crc, prev = 0, 0
    for b in buf:
        window = ((prev << 8) | b) & 0xFFFF
        prev = b
        crc = (((crc & 0x7FFF) << 1) ^ 0x8005) if crc & 0x8000 else (crc << 1) & 0xFFFF
        crc ^= window
    return crc

def tel(addr, cmd, data):
    body = bytes([0x02, addr]) + (len(data) + 1).to_bytes(2, "little") + bytes([cmd]) + bytes(data)
    return body + crc16(body).to_bytes(2, "little")

def b0(n, unit=0, partial=0, quarter=0, idx=None, base=500):
    count = n | (quarter << 11) | (partial << 13) | (unit << 14)
    data = count.to_bytes(2, "little")
    for i in range(n):
        data += ((base + 7 * i) & 0x1FFF).to_bytes(2, "little")
    if idx is not None:
        data += bytes(idx)
    return tel(0x80, 0xB0, data + b"\x10")

seeds = {
    "status-request": tel(0, 0x31, b""),
    "start-stream": tel(0, 0x20, b"\x24"),
    "password": tel(0, 0x20, b"\x00SICK_LMS"),
    "variant": tel(0, 0x3B, b"\xb4\x00\x32\x00"),
    "ack-a0": b"\x06" + tel(0x80, 0xA0, b"\x00\x10"),
    "nak-92": b"\x15" + tel(0x80, 0x92, b"\x10"),
    "b0-181-cm": b0(181, unit=0),
    "b0-361-mm": b0(361, unit=1),
    "b0-401-idx": b0(401, unit=1, idx=(7, 9)),
    "b0-partial": b0(181, unit=1, partial=1, quarter=0) + b0(180, unit=1, partial=1, quarter=2),
    "garbage-then-b0": bytes([0x02, 0x80, 0xD6, 0x02, 0xB0, 0x02]) + b0(181, unit=1),
}
damaged = bytearray(b0(181, unit=1))
damaged[100] ^= 0x40
seeds["damaged-then-b0"] = bytes(damaged) + b0(181, unit=1)

out = sys.argv[1] if len(sys.argv) > 1 else "corpus/sick_telegram"
os.makedirs(out, exist_ok=True)
for name, data in seeds.items():
    with open(os.path.join(out, name), "wb") as f:
        f.write(data)
