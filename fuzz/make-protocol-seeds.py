#!/usr/bin/python3
"""Seeds for fuzz/fuzz_protocol.c, written to fuzz/corpus/protocol/.

Each seed is two control bytes (the client's state; the reader's limit and
chunk size) then a stream of frames: the messages a session carries, built
with the Python module protoc generates from the schema:

    protoc --python_out=DIR -Ilib/liblasmap/protocol lib/liblasmap/protocol/lasmap.proto
    PYTHONPATH=DIR /usr/bin/python3 fuzz/make-protocol-seeds.py OUTDIR
"""
import math
import os
import struct
import sys

import lasmap_pb2 as pb


def frame(env):
    b = env.SerializeToString()
    return struct.pack('<I', len(b)) + b


def welcome():
    e = pb.Envelope(in_reply_to=1)
    w = e.welcome
    w.protocol_version = 1
    w.server_name = 'lasmapd seed'
    w.client_id = 3
    w.max_frame_bytes = 65536
    w.robot = pb.ROBOT_SIMULATED
    l = w.laser
    l.available = True
    l.rays = 181
    l.start_angle_rad = -math.pi / 2
    l.step_rad = math.pi / 180
    l.max_range_m = 8.0
    l.units = pb.UNITS_MM
    w.motors.wheel_base_m = 0.4
    return frame(e)


def scan(seq, rays=181, dropped=0):
    e = pb.Envelope()
    s = e.scan
    s.seq = seq
    s.timestamp_s = 1.7e9 + seq
    s.start_angle_rad = -math.pi / 2
    s.step_rad = math.pi / (rays - 1)
    s.max_range_m = 8.0
    s.ranges_m.extend(1.0 + 0.01 * i for i in range(rays))
    s.status.extend(1 if i % 10 == 9 else 0 for i in range(rays))
    s.telegram_rx_mono_s = 100.0 + seq
    if dropped:
        s.dropped = dropped
    s.odometry.x_m = 0.1 * seq
    return frame(e)


def position(holder=''):
    e = pb.Envelope()
    p = e.position_state
    p.odometry.x_m, p.odometry.y_m, p.odometry.theta_rad = 1.5, -0.25, 0.5
    p.v_mps, p.w_radps = 0.2, 0.1
    p.holder = holder
    p.you_hold = holder == 'me'
    p.bus_ok = True
    p.deadman_ms = 500
    return frame(e)


def error(code, req=0, fatal=False, holder=''):
    e = pb.Envelope(in_reply_to=req)
    e.error.code = code
    e.error.message = 'seed error'
    e.error.fatal = fatal
    if holder:
        e.error.holder = holder
    return frame(e)


def simple(field, **kw):
    e = pb.Envelope(**kw)
    getattr(e, field).SetInParent()
    return frame(e)


def client_requests():
    out = b''
    e = pb.Envelope(id=1)
    e.hello.protocol_version = 1
    e.hello.token = b's3cret'
    e.hello.client_name = 'seed'
    out += frame(e)
    e = pb.Envelope(id=2)
    e.subscribe.devices.extend([pb.DEVICE_LASER, pb.DEVICE_POSITION])
    out += frame(e)
    e = pb.Envelope(id=3)
    e.pad.command = pb.PAD_FORWARD_LEFT
    e.pad.speed_percent = 40
    out += frame(e)
    e = pb.Envelope(id=4)
    e.velocity.v_mps, e.velocity.w_radps = 0.2, -0.1
    out += frame(e)
    e = pb.Envelope(id=5)
    e.set_laser_config.resolution_cdeg = 25
    e.set_laser_config.fov_deg = 100
    out += frame(e)
    return out


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    seeds = {
        'session': b'\x00\x08' + welcome() + simple('ok', in_reply_to=2) + scan(1)
        + position() + scan(2, dropped=3) + simple('ping') + frame(pb.Envelope()),
        'ready-scans': b'\x03\x1a' + scan(5) + scan(6, rays=361) + scan(7, rays=2),
        'motors': b'\x07\x00' + simple('ok', in_reply_to=1) + position('me')
        + error(pb.ERROR_MOTORS_HELD, 9, holder='gui on pc') + position('other'),
        'refused': b'\x00\x08' + error(pb.ERROR_BAD_TOKEN, 1, fatal=True),
        'laser-info': b'\x01\xf8' + frame(pb.Envelope(laser_info=pb.LaserInfo(
            available=True, rays=401, resolution_cdeg=25, fov_deg=100)))
        + frame(pb.Envelope(device_status=pb.DeviceStatus(
            device=pb.DEVICE_LASER, available=False, detail='unplugged'))),
        'bye': b'\x01\x08' + frame(pb.Envelope(bye=pb.Bye(reason='shutting down'))),
        'requests': b'\x01\x48' + client_requests(),
        'too-large': b'\x01\x00' + struct.pack('<I', 1000) + b'\x00' * 8,
        'truncated': b'\x01\x08' + welcome()[:-3],
        'garbage': b'\x03\x08' + struct.pack('<I', 5) + b'\xff\xff\xff\xff\x0f',
    }
    for name, data in seeds.items():
        with open(os.path.join(out, name), 'wb') as f:
            f.write(data)


if __name__ == '__main__':
    main()
