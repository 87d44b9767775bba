"""Link settings: defaults as docs/design.md states them, strict loading, cross-field checks."""

from __future__ import annotations

import pytest

from link.params import ParamError
from link.settings import load_settings, period_us, ratio


def test_defaults_match_design():
    s = load_settings()
    assert (s.rates.plant_hz, s.rates.fcs_hz, s.rates.drogue_hz) == (200, 100, 50)
    assert (s.rates.gcs_heartbeat_hz, s.rates.telemetry_hz) == (1, 10)
    assert (s.mavlink.fcs_system_id, s.mavlink.fcs_component_id) == (1, 1)
    assert s.mavlink.gcs_url == "udpout:127.0.0.1:14550"
    assert s.mavlink.link_loss_timeout_s <= 1.0
    assert s.zenoh.mode == "peer" and s.zenoh.multicast_scouting is False
    assert s.zenoh.tanker_listen.startswith("tcp/127.0.0.1:")
    assert period_us(s.rates.fcs_hz) == 10_000
    assert ratio(s.rates.plant_hz, s.rates.fcs_hz) == 2


@pytest.mark.parametrize(
    ("over", "field"),
    [
        ({"rates": {"telemetry_hz": 20}}, "rates.telemetry_hz"),  # 50 and 20: no integer ratio
        ({"rates": {"fcs_hz": 125}}, "rates.fcs_hz"),  # 200 / 125
        ({"rates": {"drogue_hz": 40}}, "rates.drogue_hz"),  # 100 / 40
        ({"rates": {"fcs_hz": 3}}, "rates.fcs_hz"),  # no integer period in us
        ({"rates": {"fcs_hz": 400, "plant_hz": 200}}, "rates.fcs_hz"),  # FCS faster than plant
        ({"rates": {"plant_hz": 0}}, "link.rates.plant_hz"),  # below minimum
        ({"rates": {"plant_hz": 200.5}}, "link.rates.plant_hz"),  # not an integer
        ({"mavlink": {"link_loss_timeout_s": 2.0}}, "link.mavlink.link_loss_timeout_s"),
        ({"mavlink": {"fcs_port": 70000}}, "link.mavlink.fcs_port"),
        ({"mavlink": {"bogus": 1}}, "link.mavlink.bogus"),
        ({"mavlink": {"fcs_port": 14600}}, "mavlink.fcs_port"),  # same as plant_port
        ({"zenoh": {"mode": "client"}}, "zenoh.mode"),
        ({"zenoh": {"fcs_connect": "127.0.0.1:7447"}}, "zenoh.fcs_connect"),
        ({"zenoh": {"drogue_key": "aar/*/drogue"}}, "zenoh.drogue_key"),
        ({"zenoh": {"event_key": "aar//event"}}, "zenoh.event_key"),
    ],
)
def test_bad_settings_name_the_field(over, field):
    with pytest.raises(ParamError) as exc:
        load_settings(overrides=over)
    assert exc.value.field == field


def test_missing_file_is_a_param_error(tmp_path):
    with pytest.raises(ParamError):
        load_settings(tmp_path / "nope.toml")


def test_period_and_ratio_refuse_non_integers():
    with pytest.raises(ParamError):
        period_us(7)
    with pytest.raises(ParamError):
        ratio(100, 30)
