"""The paper's prototype (Table 1 plus the assumed Figure 10 dimensions) and the assumptions
it rests on (docs/model.md, "Assumptions of the prototype"). SI throughout.
"""

from __future__ import annotations

from pydantic import BaseModel

from ._models import Cart, Magnet, Robot, Sheet

__all__ = ["ASSUMPTIONS", "assumptions_kept", "prototype"]


#: Dimensions the paper does not give (Figure 10 has no numbers): assumed, overridable.
ASSUMPTIONS: dict[str, str] = {
    "master.magnet.height_m": "magnet centre 8 mm above the master surface",
    "slave.magnet.height_m": "magnet centre 6 mm above the slave surface",
    "master.wheel_x_m": "driven wheel 40 mm behind the magnet (trailing)",
    "master.skid_x_m": "skid 40 mm ahead of the magnet (leading)",
    "slave.wheel_x_m": (
        "slave wheel 20 mm AHEAD of its magnet in the direction of travel "
        "(own x = -20 mm: the slave's +x points against the travel)"
    ),
    "slave.skid_x_m": (
        "slave skid 20 mm BEHIND its magnet in the direction of travel "
        "(own x = +20 mm: the slave's +x points against the travel)"
    ),
    "master.wheel_radius_m": "driven wheel radius 16 mm",
    "slave.wheel_radius_m": "slave wheel radius 6 mm",
    "master.com_x_m": "master centre of mass 10 mm behind the magnet",
    "master.com_y_m": "master centre of mass 15 mm above the magnet (away from the sheet)",
    "slave.com_x_m": "slave centre of mass in line with its magnet",
    "slave.com_y_m": "slave centre of mass 4 mm above its magnet (away from the sheet)",
    "sheet.thickness_m": "typical sheet, 3 mm",
    "sheet.park_thickness_m": "parking gap 20 mm (paper's Fig. 14b dashed curve)",
    "sheet.ramp_angle_deg": "ramp angle 10 degrees",
    "sheet.bend_radius_m": "bend radius 0.3 m (Experiment 2)",
    "master.magnet.diameter_m": "NdFeB cylinder 13.5 mm x 6.7 mm at 1.3 T has the paper's moment",
    "slave.magnet.diameter_m": "NdFeB cylinder 13.5 mm x 6.7 mm at 1.3 T has the paper's moment",
    "master.magnet.length_m": "cylinder 6.7 mm long (with 13.5 mm and 1.3 T: the paper's moment)",
    "slave.magnet.length_m": "cylinder 6.7 mm long (with 13.5 mm and 1.3 T: the paper's moment)",
    "master.track_width_m": "driven wheels 60 mm apart on one axle (3-D model)",
    "slave.track_width_m": "slave wheels 30 mm apart (3-D model)",
    "master.side_friction": (
        "not set: the driven wheels grip sideways with their wheel_friction (isotropic cone, "
        "3-D model)"
    ),
    "slave.side_friction": "slave wheels' side grip 0.5, hard rubber on the sheet (3-D model)",
    "master.magnet.polarization_T": "NdFeB, 1.3 T (a common grade; not given by the paper)",
    "slave.magnet.polarization_T": "NdFeB, 1.3 T (a common grade; not given by the paper)",
}


#: Assumptions that hold only together with other fields (the cylinder that "has the paper's
#: moment" needs its diameter, length, polarisation and moment all unchanged).
_ASSUMED_WITH: dict[str, tuple[str, ...]] = {
    f"{cart}.magnet.{name}_m": tuple(
        f"{cart}.magnet.{other}"
        for other in ("diameter_m", "length_m", "polarization_T", "moment_Am2")
    )  # fmt: skip
    for cart in ("master", "slave")
    for name in ("diameter", "length")
}


def _field_values(model: BaseModel, prefix: str = "") -> dict[str, object]:
    out: dict[str, object] = {}
    for name in type(model).model_fields:
        value = getattr(model, name)
        if isinstance(value, BaseModel):
            out.update(_field_values(value, f"{prefix}{name}."))
        else:
            out[prefix + name] = value
    return out


def assumptions_kept(robot: Robot) -> dict[str, str]:
    """The :data:`ASSUMPTIONS` that still describe ``robot``: field path -> the assumption.

    An assumption holds where the design keeps the prototype's value (and the values it goes
    with, for the magnets' assumed size); a value the design changed is the user's, and the
    assumption's words ("typical sheet, 3 mm") would be wrong next to it.
    """
    given, assumed = _field_values(robot), _field_values(prototype())
    return {
        path: text
        for path, text in ASSUMPTIONS.items()
        if all(given[p] == assumed[p] for p in _ASSUMED_WITH.get(path, (path,)))
    }


def prototype() -> Robot:
    """The paper's prototype: Table 1 values plus the assumed Figure 10 dimensions.

    The magnets are point dipoles of 0.995 A·m² (the paper's model). Their shape is also
    recorded as NdFeB cylinders, 13.5 mm diameter x 6.7 mm at 1.3 T (about the same moment),
    so the finite-magnet model can be used on the default design.
    """
    magnet = dict(
        moment_Am2=0.995,
        shape="dipole",
        diameter_m=0.0135,
        length_m=0.0067,
        polarization_T=1.3,
    )
    # Table 1 and the assumed Figure 10 geometry (docs/model.md, "Assumptions of the
    # prototype"), as (master, slave); each cart's
    # own frame: the slave's +x points against the direction of travel
    carts = {
        "mass_kg": (0.200, 0.045),
        "wheel_x_m": (-0.040, -0.020),
        "skid_x_m": (0.040, 0.020),
        "wheel_radius_m": (0.016, 0.006),
        "com_x_m": (-0.010, 0.0),
        "com_y_m": (0.015, 0.004),
        "wheel_friction": (0.67, 0.01),
        "skid_friction": (0.05, 0.05),
        # the three-dimensional model's lateral geometry (assumed)
        "track_width_m": (0.06, 0.03),
        "side_friction": (None, 0.5),  # the master: its traction coefficient (isotropic)
    }
    heights_m = (0.008, 0.006)
    master, slave = (
        Cart(magnet=Magnet(height_m=heights_m[i], **magnet), **{k: v[i] for k, v in carts.items()})
        for i in (0, 1)
    )
    return Robot(name="prototype", master=master, slave=slave, sheet=Sheet())
