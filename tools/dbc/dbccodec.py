"""Encode and decode DBC signals and AUTOSAR E2E Profile 11 protection, in Python's standard
library: the vcan tests' third-party client and candump_decode.py use it. It is written apart
from the firmware's C++ codec on purpose, so the two check each other on the bus."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dbc2cpp  # noqa: E402


def load(path):
    """Message name -> dbc2cpp.Message, and id -> Message."""
    with open(path, encoding="latin-1") as f:
        messages = dbc2cpp.parse(f.read())
    return {m.name: m for m in messages}, {m.id: m for m in messages}


def _shift(sig):
    if sig.order == "kIntel":
        return sig.start
    msb = (sig.start // 8) * 8 + (7 - sig.start % 8)
    return 63 - (msb + sig.length - 1)


def _word(data, sig):
    return int.from_bytes(bytes(data).ljust(8, b"\0")[:8],
                          "little" if sig.order == "kIntel" else "big")


def raw_bits(data, sig):
    raw = (_word(data, sig) >> _shift(sig)) & ((1 << sig.length) - 1)
    if sig.signed and raw & (1 << (sig.length - 1)):
        raw -= 1 << sig.length
    return raw


def put_raw(data, sig, raw):
    mask = ((1 << sig.length) - 1) << _shift(sig)
    word = (_word(data, sig) & ~mask) | ((raw << _shift(sig)) & mask)
    data[:8] = word.to_bytes(8, "little" if sig.order == "kIntel" else "big")


def decode(msg, data):
    """Signal name -> physical value (None for the SNA value), honouring the multiplexor."""
    out, page = {}, None
    for sig in msg.signals:
        if sig.mux == -2:
            page = raw_bits(data, sig)
    for sig in msg.signals:
        if sig.mux >= 0 and sig.mux != page:
            continue
        raw = raw_bits(data, sig)
        out[sig.name] = None if raw == sig.invalid_raw else raw * sig.factor + sig.offset
    return out


def encode(msg, values, raw=None):
    """An 8-byte payload with the given physical values (and raw values by name)."""
    data = bytearray(msg.dlc)
    for sig in msg.signals:
        if sig.name in values:
            put_raw(data, sig, round((values[sig.name] - sig.offset) / sig.factor))
        if raw and sig.name in raw:
            put_raw(data, sig, raw[sig.name])
    return data


def crc8_j1850(data, crc=0x00):
    """CRC-8, polynomial 0x1D, not reflected, no final xor (E2E Profile 11's effective form)."""
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc


def e2e_crc(data_id, data):
    return crc8_j1850(bytes([data_id & 0xFF, data_id >> 8]) + bytes(data[1:]))


def protect(msg, data, counter):
    """Writes the 4-bit counter and the CRC (byte 0) of an E2E-protected payload."""
    data[1] = (data[1] & 0xF0) | (counter % 15)
    data[0] = e2e_crc(msg.data_id, data)
    return data


def check(msg, data):
    return len(data) == msg.dlc and data[0] == e2e_crc(msg.data_id, data) and (data[1] & 15) < 15
