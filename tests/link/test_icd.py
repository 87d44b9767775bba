"""The interface control document (docs/ICD.md) matches the code's registry, and the
registry matches the codecs: every MAVLink field named exists in the common dialect, every
message the encoders put on the HIL link is in the registry, and the zenoh rows spell the
payload struct layouts."""

from __future__ import annotations

import re
from pathlib import Path

from link import mavlink_codec as mc
from link import registry, zenoh_link
from link.messages import ActuatorCommand, OwnShipState

DOC = Path(__file__).resolve().parents[2] / "docs" / "ICD.md"


def _doc_table() -> str:
    text = DOC.read_text(encoding="utf-8")
    begin, end = text.index(registry.BEGIN), text.index(registry.END)
    return text[begin + len(registry.BEGIN) : end]


def test_document_table_matches_registry():
    doc_rows = registry.parse_markdown(_doc_table())
    code_rows = registry.icd_rows()
    assert len(doc_rows) == len(code_rows)
    for d, c in zip(doc_rows, code_rows, strict=True):
        assert d == c, (
            f"docs/ICD.md differs from link.registry (python -m link.registry): {d} != {c}"
        )


def test_render_parse_round_trip():
    rows = registry.icd_rows()
    assert registry.parse_markdown(registry.render_markdown(rows)) == rows


def test_mavlink_rows_name_real_fields():
    for row in registry.icd_rows():
        if row.link in ("drogue", "event"):
            continue
        cls = getattr(mc.mavlink, f"MAVLink_{row.message.lower()}_message")
        base = row.field.split("[")[0]
        assert base in cls.fieldnames, f"{row.message}.{base}"


def test_hil_messages_are_the_registered_ones():
    enc = mc.MavlinkEncoder(2, 1)
    s = OwnShipState(
        0, 0, (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, 0.0
    )
    own = {m.get_type() for m in mc.mavlink.MAVLink(None).parse_buffer(enc.own_ship(s))}
    act = {
        m.get_type()
        for m in mc.mavlink.MAVLink(None).parse_buffer(
            enc.actuators(ActuatorCommand(0, 0, 50, 50, 50, 50, 100))
        )
    }
    rows = registry.icd_rows()
    assert own == {r.message for r in rows if r.link == "HIL own-ship"}
    assert act == {r.message for r in rows if r.link == "HIL actuators"}
    # every ODOMETRY field is documented
    odo = {r.field for r in rows if r.message == "ODOMETRY"}
    assert odo == set(mc.mavlink.MAVLink_odometry_message.fieldnames)


_STRUCT = {"4s": "4s", "u16": "H", "i64": "q", "f64": "d"}


def test_zenoh_rows_spell_the_payload_layout():
    rows = registry.icd_rows()
    for link, st in (("drogue", zenoh_link._DROGUE), ("event", zenoh_link._EVENT)):
        fmt = "<" + "".join(_STRUCT[r.wire_type] for r in rows if r.link == link)
        # expand repeat counts ("9d" -> "ddddddddd"; "4s" is one field) before comparing
        expanded = re.sub(r"(\d+)([a-rt-zA-Z])", lambda m: m.group(2) * int(m.group(1)), st.format)
        assert fmt == expanded, link


def test_registry_uses_the_settings():
    rows = registry.icd_rows()
    eps = {r.endpoint for r in rows}
    assert "udp 127.0.0.1:14601" in eps and "aar/tanker/drogue/state" in eps
    assert any(re.fullmatch(r"\d+ Hz", r.rate) for r in rows)
