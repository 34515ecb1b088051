"""The emulated firmware's wire layer on its own: TOC encoding and CRC, quaternions, log packing, params, LOCO2, router."""

from __future__ import annotations

import struct
import zlib

import numpy as np
import pytest
from cflib.crazyflie.log import LogTocElement
from cflib.crazyflie.param import ParamTocElement
from cflib.utils.encoding import compress_quaternion
from cflib.utils.encoding import decompress_quaternion as cflib_decompress_quaternion

from cfswarm.cflib_backend.setpoints import FULL_STATE_DTYPE, compress_yaw_quaternions, encode_full_state
from cfswarm.swarm_state import References
from sim.crtp_services import crtp
from sim.crtp_services.link import LinkService
from sim.crtp_services.log import BlockLayout, LogService
from sim.crtp_services.mem import loco2_image
from sim.crtp_services.param import ParamService, pack_value
from sim.crtp_services.router import Router
from sim.crtp_services.toc import (
    LOG_FLOAT, LOG_FP16, LOG_INT16, LOG_UINT8, LOG_UINT16, PARAM_TYPES, LogToc, ParamEntry, ParamToc,
    compress_quaternions, decompress_quaternion, toc_crc, toc_item_reply,
)
from sim.params import ParamStore
from sim.wire import quantise_full_state


def unit_quaternions(n: int, seed: int) -> np.ndarray:
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_log_toc_item_parses_in_cflib_with_its_name_and_type():
    toc = LogToc()
    ident = toc.ids["stateEstimateZ.vx"]
    element = LogTocElement(ident, toc.items[ident][3:])
    assert (element.group, element.name, element.ctype) == ("stateEstimateZ", "vx", "int16_t")


def test_param_toc_item_carries_persistent_and_readonly_flags_cflib_understands():
    toc = ParamToc.from_store(ParamStore(1))
    gain = ParamTocElement(toc.ids["posCtlPid.xKp"], toc.items[toc.ids["posCtlPid.xKp"]][3:])
    deck = ParamTocElement(toc.ids["deck.bcLoco"], toc.items[toc.ids["deck.bcLoco"]][3:])
    assert gain.is_extended() and gain.pytype == "<f"
    assert deck.access == ParamTocElement.RO_ACCESS


def test_toc_item_has_no_padding_after_the_name():
    assert toc_item_reply(7, LOG_FLOAT, "pm", "vbat") == b"\x02\x07\x00\x07pm\x00vbat\x00"


def test_toc_crc_chains_zlib_crc32_over_previous_crc_type_and_name():
    first = zlib.crc32(struct.pack("<I", 0) + b"\x07x")
    assert toc_crc([(7, "x"), (2, "y")]) == zlib.crc32(struct.pack("<I", first) + b"\x02y")


def test_param_toc_crc_ignores_values_so_the_cache_key_survives_writes():
    store = ParamStore(1)
    before = ParamToc.from_store(store).crc
    store.set(0, "posCtlPid.xKp", 3.5)
    assert ParamToc.from_store(store).crc == before


def test_every_toc_name_fits_a_30_byte_reply():
    toc = LogToc()
    params = ParamToc.from_store(ParamStore(1))
    assert max(len(item) for item in toc.items + params.items) <= crtp.MAX_PAYLOAD


def test_sim_quaternion_compression_matches_cflib_bit_for_bit():
    q = unit_quaternions(200, seed=1)
    ours = compress_quaternions(q)
    assert ours.tolist() == [compress_quaternion(row) for row in q]


def test_quaternion_decompression_matches_cflib():
    q = unit_quaternions(200, seed=2)
    packed = compress_quaternions(q)
    ours = np.array([decompress_quaternion(int(c)) for c in packed])
    assert np.allclose(ours, [cflib_decompress_quaternion(int(c)) for c in packed], atol=1e-12)


def test_yaw_quaternion_compression_matches_cflib():
    yaw = np.linspace(-np.pi, np.pi, 37)
    quaternions = [[0.0, 0.0, np.sin(y / 2), np.cos(y / 2)] for y in yaw]
    assert compress_yaw_quaternions(yaw).tolist() == [compress_quaternion(q) for q in quaternions]


def test_full_state_payload_has_cflib_layout_in_mm():
    refs = References(np.array([[1.2345, -0.5, 0.75]]), np.array([[0.1, 0.0, -0.2]]), np.array([[0.0, 0.3, 0.0]]))
    payload = encode_full_state(refs)[0]
    assert len(payload) == FULL_STATE_DTYPE.itemsize == 29
    assert struct.unpack("<BhhhhhhhhhIhhh", payload)[:10] == (6, 1234, -500, 750, 100, 0, -200, 0, 300, 0)


class PacketSink:
    """Stands where cflib's Commander expects its Crazyflie: keeps the packets cflib's own encoder built."""

    def __init__(self):
        self.packets = []

    def send_packet(self, packet) -> None:
        self.packets.append(bytes(packet.data))


def test_full_state_payload_is_byte_for_byte_what_cflib_sends():
    from cflib.crazyflie.commander import Commander

    rng = np.random.default_rng(7)
    values = rng.uniform(-5.0, 5.0, (200, 3, 3))
    values[:20] = np.round(values[:20], 3) + 0.0005  # half-millimetre values: truncated, not rounded
    sink = PacketSink()
    commander = Commander(sink)
    for pos, vel, acc in values:
        commander.send_full_state_setpoint(pos, vel, acc, [0.0, 0.0, 0.0, 1.0], 0.0, 0.0, 0.0)
    ours = encode_full_state(References(values[:, 0].copy(), values[:, 1].copy(), values[:, 2].copy()))
    assert ours == sink.packets


def test_the_simulated_radio_quantises_as_the_cflib_backend_encodes():
    rng = np.random.default_rng(8)
    values = rng.uniform(-3.0, 3.0, (50, 3, 3))
    wire = np.empty((3, 50, 3))
    assert quantise_full_state(values[:, 0].copy(), values[:, 1].copy(), values[:, 2].copy(), wire, np.empty(50, bool))
    payloads = encode_full_state(References(values[:, 0].copy(), values[:, 1].copy(), values[:, 2].copy()))
    sent = np.array([struct.unpack("<Bhhhhhhhhh", p[:19])[1:] for p in payloads]).reshape(50, 3, 3) / 1000.0
    assert np.array_equal(sent, np.moveaxis(wire, 0, 1))


def test_log_block_packs_id_timestamp_and_values_in_fetch_types():
    layout = BlockLayout((0, 1, 2), (LOG_FLOAT, LOG_UINT16, LOG_FP16))
    stored = np.array([[1.5, 40000.0, 2.25]])
    [payload] = layout.pack(np.array([3]), 0x1234567, stored)
    assert payload[0] == 3 and payload[1:4] == b"\x67\x45\x23"
    assert struct.unpack("<fHe", payload[4:]) == (1.5, 40000, 2.25)


def test_fetch_as_conversion_truncates_and_saturates_like_a_c_cast():
    layout = BlockLayout((0, 1), (LOG_INT16, LOG_UINT8))
    [payload] = layout.pack(np.array([1]), 0, np.array([[-1234.9, 300.0]]))
    assert struct.unpack("<hB", payload[4:]) == (-1234, 255)


def control(service: LogService, *payload: int) -> tuple[int, int, int]:
    [reply] = service.handle(0, 1, bytes(payload))
    return tuple(reply[1:])


def test_log_block_over_26_bytes_is_refused_with_e2big():
    service = LogService(LogToc(), 1)
    entries = [b for k in range(7) for b in (0x77, k, 0)]  # 7 floats = 28 bytes
    assert control(service, 0x06, 1, *entries) == (0x06, 1, crtp.E2BIG)


def test_creating_an_existing_block_answers_eexist():
    service = LogService(LogToc(), 1)
    assert control(service, 0x06, 1, 0x77, 0, 0) == (0x06, 1, 0)
    assert control(service, 0x06, 1, 0x77, 0, 0) == (0x06, 1, crtp.EEXIST)


def test_starting_an_unknown_block_answers_enoent():
    assert control(LogService(LogToc(), 1), 0x03, 9, 10) == (0x03, 9, crtp.ENOENT)


def test_log_reset_reply_is_three_bytes():
    assert control(LogService(LogToc(), 1), 0x05) == (0x05, 0, 0)


def test_started_block_falls_due_once_per_period():
    service = LogService(LogToc(), 2)
    control(service, 0x06, 1, 0x77, 0, 0)
    control(service, 0x03, 1, 2)  # 20 ms
    stored = np.zeros((2, len(service.toc)))
    link = np.ones(2, dtype=bool)
    counts = [len(service.due_packets(t, stored, link)) for t in range(0, 101, 10)]
    assert sum(counts) == 5


def test_param_read_reply_is_id_status_and_exact_value_size():
    store = ParamStore(1)
    toc = ParamToc.from_store(store)
    service = ParamService(toc, store)
    ident = toc.ids["posCtlPid.thrustBase"]
    [reply] = service.handle(0, 1, struct.pack("<H", ident))
    assert reply[1:] == struct.pack("<HBH", ident, 0, 36000)


def test_param_write_to_read_only_param_gets_no_reply_and_changes_nothing():
    store = ParamStore(1)
    toc = ParamToc.from_store(store)
    ident = toc.ids["deck.bcLoco"]
    assert ParamService(toc, store).handle(0, 2, struct.pack("<HB", ident, 0)) == []
    assert store.get(0, "deck.bcLoco") == 1


def test_loco2_image_lists_anchor_ids_active_ids_and_pages():
    anchors = {0: ((1.0, 2.0, 3.0), False), 5: ((4.0, 5.0, 6.0), True)}
    assert loco2_image(anchors, 0x0000, 17)[:3] == bytes((2, 0, 5))
    assert loco2_image(anchors, 0x1000, 17)[:2] == bytes((1, 5))
    page = loco2_image(anchors, 0x2000 + 0x100 * 5, 13)
    assert struct.unpack("<fff?", page) == (4.0, 5.0, 6.0, True)


def test_router_counts_datagrams_no_service_can_decode():
    router = Router([LinkService()], n_drones=2)
    assert router.route(1, b"") == [] and router.route(1, b"\x10\x00") == []
    assert router.dropped.tolist() == [0, 2]


def test_router_answers_the_udp_scan_probe():
    assert Router([LinkService()], n_drones=1).route(0, crtp.SCAN_PROBE) == [b"\xf3"]


def test_empty_datagram_is_malformed():
    with pytest.raises(crtp.MalformedPacket):
        crtp.parse(b"")


def test_datagram_with_more_than_30_payload_bytes_is_malformed():
    with pytest.raises(crtp.MalformedPacket):
        crtp.parse(bytes(32))


def test_header_reserved_bits_are_ignored():
    assert crtp.parse(b"\xfd\x00") == crtp.Packet(15, 1, b"\x00")


def test_setpoint_carrying_a_nan_is_dropped_and_counted_not_flown():
    from sim.crtp_services import EmulatedFirmware
    from sim.serve import default_starts
    from sim.swarm import CrazyflieSwarm

    swarm = CrazyflieSwarm(1, default_starts(1), np.random.default_rng(3))
    firmware = EmulatedFirmware(swarm, 1)
    assert firmware.receive(0, b"\x3c" + struct.pack("<fffH", 0.0, 0.0, float("nan"), 30000)) == []
    swarm.step(0.5)
    assert firmware.dropped[0] == 1 and np.isfinite(swarm.truth_position).all()


@pytest.mark.parametrize("type_code", sorted(PARAM_TYPES))
def test_param_value_of_every_firmware_type_unpacks_with_cflibs_format(type_code):
    entry = ParamEntry("group", "name", type_code, persistent=False, readonly=False)
    cflib_format = ParamTocElement.types[type_code][1]
    value = 1.5 if entry.is_float else (200 if cflib_format[1].isupper() else -100)
    (decoded,) = struct.unpack(cflib_format, pack_value(entry, value))
    assert decoded == value
