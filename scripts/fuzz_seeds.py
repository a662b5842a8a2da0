#!/usr/bin/env python3
"""Writes the binary seed corpora of the fuzz targets whose input is not a text file of the
repository (serial_reply, slcan_frame, modbus_registers, modbus_response) into fuzz/seeds/.

The byte layouts are the ones `fuzz/src/checks.rs` reads; run from the repository root:
    python3 scripts/fuzz_seeds.py
"""
import os
import struct


def crc16(data: bytes) -> int:
    crc = 0xFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ 0xA001 if crc & 1 else crc >> 1
    return crc


def write(target: str, name: str, data: bytes) -> None:
    folder = os.path.join("fuzz", "seeds", target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


def serial(prefix, sep, unit, joints, fmt, number, reply):
    head = bytes([prefix, sep, unit, joints]) + struct.pack("<II", 4, 3)
    return head + bytes([fmt, number]) + reply.encode()


write("serial_reply", "joints_deg", serial(0, 0, 0, 6, 0, 1, "J 10.5 -20 30 0 45.25 90"))
write("serial_reply", "joints_comma", serial(2, 1, 1, 6, 1, 1, "POS:0.1,-0.2,0.3,0,1.5,3.14159"))
write("serial_reply", "frame_fanuc", serial(3, 0, 0, 6, 0, 2, "UF 2 100.000 -20.500 3.000 0.000 0.000 90.000"))
write("serial_reply", "frame_abb", serial(3, 0, 0, 7, 2, 3, "UF 3 1 2 3 1 0 0 0"))

for name, line in [
    ("sdo_request", "t60184064600000000000"),
    ("sdo_reply", "t58184364600010270000"),
    ("sdo_abort", "t58188064600000000206"),
    ("sync", "t0800"),
    ("tpdo", "t18141027000000"),
]:
    write("slcan_frame", name, line.encode())


def registers(vtype, order, scale, offset, table, start, count, unit, rev, fmt, fstart, words):
    data = bytes([vtype, order, scale, offset, 0, table]) + struct.pack("<HQ", start, count)
    data += bytes([unit]) + (bytes([1]) + struct.pack("<H", rev) if rev is not None else bytes([0]))
    data += bytes([fmt]) + struct.pack("<H", fstart)
    return data + b"".join(struct.pack("<H", w) for w in words)


ur_words = [0] * 56
ur_words[0:6] = [500, 1570, 0, 3000, 6283, 100]
ur_words[50:56] = [0, 65535, 0, 0, 65535, 1]
write("modbus_registers", "ur", registers(1, 0, 1, 0, 0, 270, 6, 1, 320, 4, 128, ur_words))
f32_words = []
for v in [10.0, -20.0, 30.5, 0.0, 45.0, 90.0]:
    hi, lo = struct.unpack(">HH", struct.pack(">f", v))
    f32_words += [hi, lo]
write("modbus_registers", "plc_f32", registers(4, 0, 0, 0, 1, 0, 6, 0, None, 0, 100, f32_words))
write("modbus_registers", "i16_low_first", registers(0, 1, 2, 1, 0, 10, 3, 0, None, 1, 0, [1, 2, 3, 4, 5, 6]))


def tcp_reply(tid, fc, body: bytes) -> bytes:
    pdu = bytes([fc]) + body
    return struct.pack(">HHHB", tid, 0, len(pdu) + 1, 1) + pdu


def words_body(words):
    return bytes([2 * len(words)]) + b"".join(struct.pack(">H", w) for w in words)


# flags: bit 0 RTU, bit 1 append the CRC, bits 2-3 the request; then the map (0 UR, 1 PLC).
write("modbus_response", "tcp_ur_joints", bytes([0, 0]) + tcp_reply(0, 3, words_body(ur_words)))
write("modbus_response", "tcp_plc_joints", bytes([0, 1]) + tcp_reply(0, 4, words_body(f32_words)))
write("modbus_response", "tcp_plc_frame", bytes([4, 1]) + tcp_reply(0, 3, words_body(f32_words)))
write("modbus_response", "tcp_exception", bytes([0, 1]) + tcp_reply(0, 0x84, bytes([2])))
write("modbus_response", "tcp_write", bytes([8, 1]) + tcp_reply(0, 16, struct.pack(">HH", 100, 12)))
rtu = bytes([1, 4]) + words_body(f32_words)
write("modbus_response", "rtu_plc_joints_crc", bytes([3, 1]) + rtu)
write("modbus_response", "rtu_plc_frame_crc", bytes([7, 1]) + bytes([1, 3]) + words_body(f32_words))
write("modbus_response", "rtu_bad_crc", bytes([1, 1]) + rtu + struct.pack("<H", crc16(rtu) ^ 0x5A5A))
