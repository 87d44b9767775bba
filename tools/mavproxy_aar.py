"""A MAVProxy module that teaches MAVProxy the FCS's mode names.

pymavlink's common dialect has no standard-modes messages (AVAILABLE_MODES), and MAVProxy
names a generic helicopter's modes from ArduCopter's table, where the FCS's phases have no
names. Loaded into MAVProxy (``module load tools.mavproxy_aar``, with this package
importable), it adds the FCS's custom modes (``fcs.gcs_link.CUSTOM_MODE_BASE`` + phase,
docs/ICD.md) to the helicopter's mode table, so ``mode APPROACH``, ``mode BREAKAWAY`` and
``mode STATION_KEEP`` send the documented DO_SET_MODE and the console shows the phase by
name. ArduCopter's own numbers are left as they are (the FCS denies them).
"""

from __future__ import annotations

from typing import Any

from MAVProxy.modules.lib import mp_module
from pymavlink import mavutil

from fcs.gcs_link import custom_mode
from link.messages import RefuelPhase

#: custom mode number -> name, as the FCS reports them
AAR_MODES = {custom_mode(p): p.name for p in RefuelPhase}


class AarModule(mp_module.MPModule):  # type: ignore[misc]
    def __init__(self, mpstate: Any) -> None:
        super().__init__(mpstate, "aar", "aerial-refuelling FCS mode names")
        heli = mavutil.mavlink.MAV_TYPE_HELICOPTER
        # a copy: ArduCopter's table is shared by every multirotor type
        table = mavutil.AP_MAV_TYPE_MODE_MAP.get(heli) or {}
        mavutil.AP_MAV_TYPE_MODE_MAP[heli] = {**table, **AAR_MODES}
        print("aar: modes " + ", ".join(AAR_MODES.values()))


def init(mpstate: Any) -> AarModule:
    return AarModule(mpstate)
