"""The named results: the fields of :class:`~upsidedown.statics.Equilibrium` and the route
profile's columns, each with its unit, paper symbol and how the command line shows it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Output", "OUTPUTS"]


@dataclass(frozen=True)
class Output:
    """A named result (SI).

    Attributes
    ----------
    name : the field of :class:`~upsidedown.statics.Equilibrium` or the profile column.
    long_name : what it is, in words, with the paper's symbol.
    unit : SI unit (``"1"``: dimensionless).
    symbol : the paper's symbol ("" when it has none).
    label : the command line's table label (default: ``long_name``).
    display_unit, display_scale : the unit the command line shows it in, and the factor from
        SI (``slave_offset_m`` in mm: ``1e3``).
    sweepable : a sweep can record it.
    """

    name: str
    long_name: str
    unit: str
    symbol: str = ""
    label: str = ""
    display_unit: str | None = None
    display_scale: float = 1.0
    sweepable: bool = True

    @property
    def shown_unit(self) -> str:
        """The unit of the command line's table."""
        if self.display_unit is not None:
            return self.display_unit
        return "" if self.unit == "1" else self.unit


_N, _NM = "N", "N·m"
_OUTPUTS: tuple[Output, ...] = (
    Output("traction_margin", "traction margin T_mu (Eq. 19)", "1", "T_μ",
           "traction margin T_mu"),
    Output("master_wheel_normal_N", "master wheel normal force R_perp0r", _N, "R_⊥0r",
           "master wheel normal R_perp0r"),
    Output("master_skid_normal_N", "master skid normal force R_perp1r", _N, "R_⊥1r",
           "master skid normal R_perp1r"),
    Output("master_skid_friction_N", "master skid friction F_mu1r", _N, "F_μ1r",
           "master skid friction F_mu1r"),
    Output("wheel_traction_N", "traction the driven wheel transmits R_mu0r", _N, "R_μ0r",
           "wheel traction R_mu0r"),
    Output("wheel_torque_Nm", "torque at the driven wheel", _NM, "", "wheel torque"),
    Output("slave_position", "slave position s (flat, m) or alpha (cylinder, rad)", "m or rad",
           "s, α"),
    Output("slave_offset_m", "slave offset along its track from the aligned pose", "m", "",
           "slave offset (along its track)", "mm", 1e3),
    Output("slave_angle_rad", "slave misalignment angle alpha (cylinder)", "rad", "α",
           "slave misalignment angle alpha", "deg", 180 / math.pi),
    Output("slave_x_m", "slave magnet centre x, master frame", "m", "Q_f,x"),
    Output("slave_y_m", "slave magnet centre y, master frame", "m", "Q_f,y"),
    Output("slave_wheel_normal_N", "slave wheel normal force F_perp0f", _N, "F_⊥0f",
           "slave wheel normal F_perp0f"),
    Output("slave_skid_normal_N", "slave skid normal force F_perp1f", _N, "F_⊥1f",
           "slave skid normal F_perp1f"),
    Output("slave_wheel_friction_N", "slave wheel rolling resistance F_mu0f", _N, "F_μ0f"),
    Output("slave_skid_friction_N", "slave skid friction F_mu1f", _N, "F_μ1f"),
    Output("slave_virtual_force_N", "slave virtual force F_eps_f (the bumper force if parked)",
           _N, "F_εf", "slave virtual force F_eps_f (bumper when parked)"),
    Output("magnetic_force_x_N", "magnetic force on the master, x (master frame)", _N, "F_mr,x",
           "magnetic force on master, x"),
    Output("magnetic_force_y_N", "magnetic force on the master, y (master frame)", _N, "F_mr,y",
           "magnetic force on master, y"),
    Output("magnetic_torque_master_Nm", "magnetic torque on the master", _NM, "τ_mr"),
    Output("magnet_clearance_m", "free gap between the magnets' bodies (<= 0: they touch)", "m",
           "", "free gap between the magnets", "mm", 1e3),
    Output("sheet_clearance_m", "smallest clearance of a magnet's body from its face of the sheet "
           "(<= 0: in the sheet)", "m", "", "magnet clearance from the sheet", "mm", 1e3),
    Output("sheet_min_thickness_m", "thinnest sheet under the robot (<= 0: its faces meet)", "m",
           "", "thinnest sheet under the robot", "mm", 1e3),
    Output("iterations", "equilibrium solver iterations", "1"),
    # the three-dimensional model
    Output("slave_lateral_offset_m", "slave offset across the track (+z)", "m", "s_z",
           "slave offset across the track", "mm", 1e3),
    Output("slave_yaw_couple_Nm", "couple that would hold the slave's yaw (about 0)", _NM, "C",
           "slave yaw couple C (residual)"),
    Output("slave_side_force_N", "side force of the slave's wheels (+z)", _N, "L_f",
           "slave wheels' side force"),
    Output("slave_side_margin", "slave side-grip margin", "1", "", "slave side-grip margin"),
    Output("slave_wheel0_normal_N", "slave wheel normal force, +z side", _N, "",
           "slave wheel normal, +z side"),
    Output("slave_wheel1_normal_N", "slave wheel normal force, -z side", _N, "",
           "slave wheel normal, -z side"),
    Output("slave_course_stiffness_N", "yaw moment about the slave's axle per metre of offset "
           "(> 0 steers back)", "N·m/m", "M_z", "slave course stiffness M_z"),
    Output("slave_course_growth_per_m", "growth of a lateral disturbance per metre (> 0 grows)",
           "1/m", "", "slave course growth rate"),
    Output("magnetic_force_z_N", "magnetic force on the master, z (master frame)", _N, "F_mr,z",
           "magnetic force on master, z"),
    Output("magnetic_torque_master_x_Nm", "magnetic torque on the master about x (roll)", _NM,
           "", "magnetic torque on master, x"),
    Output("magnetic_torque_master_y_Nm", "magnetic torque on the master about y (yaw)", _NM,
           "", "magnetic torque on master, y"),
    Output("master_wheel0_normal_N", "master wheel normal force, +z side", _N, "",
           "master wheel normal, +z side"),
    Output("master_wheel1_normal_N", "master wheel normal force, -z side", _N, "",
           "master wheel normal, -z side"),
    Output("master_wheel0_traction_N", "master wheel traction, +z side", _N, "",
           "master wheel traction, +z side"),
    Output("master_wheel1_traction_N", "master wheel traction, -z side", _N, "",
           "master wheel traction, -z side"),
    Output("master_side_force_N", "side force of the master's wheels (+z)", _N, "L_r",
           "master wheels' side force"),
    Output("master_wheel0_side_force_N", "side force, master wheel on the +z side (most "
           "favourable split)", _N, "", "master side force, +z wheel"),
    Output("master_wheel1_side_force_N", "side force, master wheel on the -z side (most "
           "favourable split)", _N, "", "master side force, -z wheel"),
    Output("master_wheel0_usage", "cone usage, master wheel on the +z side", "1", "",
           "cone usage, +z wheel"),
    Output("master_wheel1_usage", "cone usage, master wheel on the -z side", "1", "",
           "cone usage, -z wheel"),
    Output("traction_only_margin", "traction margin without the side force", "1", "",
           "margin of the traction alone"),
    # columns of a route profile only
    Output("s_m", "path coordinate s: master travel along the route", "m", "s",
           sweepable=False),
    Output("parameter", "theta (deg) on bends and straights, heading (deg) on straights with a "
           "heading, L (m) on ramps, offset (m) in the slot", "", sweepable=False),
    Output("thickness_m", "gap under the master (sheet thickness)", "m", "t", sweepable=False),
    Output("bumper_force_N", "force on the bumper of the park slot (R_hc = F_eps_f)", _N, "R_hc",
           sweepable=False),
)  # fmt: skip

#: Every named result, by name.
OUTPUTS: dict[str, Output] = {o.name: o for o in _OUTPUTS}


def _outputs(*names: str) -> tuple[str, ...]:
    unknown = [n for n in names if n not in OUTPUTS]
    if unknown:
        raise KeyError(f"not registered outputs: {unknown}")
    return names
