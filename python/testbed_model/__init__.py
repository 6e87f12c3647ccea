"""LPTPT, the analytic model of the traction a walking rover gets from a deformable soil.

The model crate of testbed-sim (no simulator), from Python. SI units throughout, except where a
name says otherwise: ``*_mm`` (millimetres), ``*_deg`` (degrees), exactly as on the command line.

>>> import testbed_model as tm
>>> p = tm.predict(vehicle="safer-1", soil="viking-vl1", slip=1.0, sinkage_mm=10)
>>> round(p["forces_n"]["soil_force_per_leg"], 3) > 0
True

Every function raises :class:`ModelError` (a ``ValueError``) on bad input, with the message
``testbed-sim`` prints after ``error:``.
"""

from __future__ import annotations

import json
import os
from typing import Any, Optional, Sequence, Union

import numpy as np

from . import _native
from ._native import ModelError

__all__ = ["ModelError", "predict", "grid", "soils", "vehicles", "__version__"]
__version__: str = _native.__version__

PathLike = Union[str, "os.PathLike[str]"]


def _gravity(gravity: Union[str, float, None]) -> Optional[str]:
    # The CLI's parser takes the text: a float goes as its shortest round-trip repr.
    return None if gravity is None else gravity if isinstance(gravity, str) else repr(float(gravity))


def predict(
    *,
    vehicle: str,
    soil: str,
    slip: float,
    gait: Optional[str] = None,
    gravity: Union[str, float, None] = None,
    sinkage_mm: Optional[float] = None,
    stepping_angle_deg: Optional[float] = None,
    slope_deg: float = 0.0,
    surcharge_pa: float = 0.0,
    draught: str = "mckyes-2d",
    active_tension: bool = True,
    soils_file: Optional[PathLike] = None,
    vehicles_file: Optional[PathLike] = None,
    model: str = "lptpt",
) -> dict[str, Any]:
    """One vehicle on one soil at one operating point: ``testbed-sim predict --format json``.

    Args:
        vehicle: vehicle id (see :func:`vehicles`).
        soil: soil id (see :func:`soils`).
        slip: slip ratio i = 1 - V/Vt, in [0, 1] (1: no forward motion).
        gait: ``"wave"``, ``"ripple"`` or ``"tripod"`` (one the vehicle lists); default the vehicle's first.
        gravity: ``"earth"``, ``"mars"``, ``"moon"`` or m/s²; default the soil's body.
        sinkage_mm: sinkage [mm]; default the predicted Bekker + Lyasko slip sinkage.
        stepping_angle_deg: stepping angle from the horizontal [deg], in [20, 90]; default the
            vehicle's.
        slope_deg: slope [deg], in [0, 90).
        surcharge_pa: surcharge on the soil surface [Pa].
        draught: N-factors of the draught, ``"mckyes-2d"`` or ``"mckyes-ali-3d"``.
        active_tension: keep the tension zone of the Rankine active pressure.
        soils_file, vehicles_file: a TOML database replacing the built-in one.
        model: ``"lptpt"`` (the paper's) or ``"rft"`` (resistive force theory, dry
            cohesionless media only: ``predict --model rft``; a cohesive soil raises
            :class:`ModelError` with its cohesion share).

    Returns:
        The report, with the same keys as the JSON (forces in N under ``forces_n``, sinkages
        in m, the soil's parameters and sources, the analogue fields; with ``model="rft"``,
        RFT's sole and face thrust and LPTPT's forces at the same sinkage).
    """
    text = _native.predict_json(
        vehicle, soil, float(slip), gait, _gravity(gravity), sinkage_mm, stepping_angle_deg,
        float(slope_deg), float(surcharge_pa), draught, active_tension,
        _path(soils_file), _path(vehicles_file), model,
    )
    return json.loads(text)


def grid(
    soil: Union[str, Sequence[str], None] = None,
    *,
    soil_class: Optional[str] = None,
    vehicle: Union[str, Sequence[str], None] = None,
    gait: str = "wave",
    gravity: Union[str, float, None] = None,
    slip_steps: int = 101,
    sinkage_max_mm: Optional[float] = None,
    sinkage_steps: int = 101,
    slope_deg: float = 0.0,
    draught: str = "mckyes-2d",
    active_tension: bool = True,
    max_points: int = 2_000_000,
    soils_file: Optional[PathLike] = None,
    vehicles_file: Optional[PathLike] = None,
    model: str = "lptpt",
) -> dict[str, Any]:
    """Drawbar pull over soils × vehicles × slip (× sinkage): ``testbed-sim grid``.

    Args:
        soil: one soil id or several; or none, with ``soil_class``.
        soil_class: every soil of this class instead.
        vehicle: one vehicle id or several; default every vehicle of the database.
        gait: ``"wave"``, ``"ripple"`` or ``"tripod"`` (for every vehicle, whichever gaits it lists).
        gravity: ``"earth"``, ``"mars"``, ``"moon"`` or m/s²; default the soils' body.
        slip_steps: slip values from 0 to 1 (≥ 2).
        sinkage_max_mm: largest sinkage [mm] of a grid from 0; default each slip's predicted
            Lyasko sinkage.
        sinkage_steps: sinkage values (≥ 2), with ``sinkage_max_mm``.
        slope_deg: slope [deg], in [0, 90).
        max_points: refuse a grid of more points than this (the CLI's --max-points).
        model: ``"lptpt"`` or ``"rft"`` (``grid --model rft``: RFT's static sinkage where no
            sinkage grid is asked for; the slip changes nothing).

    Returns:
        ``soil`` and ``vehicle`` (lists of ids), ``gait``, ``gravity_m_s2``,
        ``gravity_source``, ``slip`` (1-D array), ``sinkage_m`` (1-D array [m], or None), and
        ``drawbar_pull_n``, an array [N] of shape (soils, vehicles, slips) or
        (soils, vehicles, slips, sinkages).
    """
    soils_, vehicles_, gait_, g, g_source, slips, sinkages, flat = _native.grid_native(
        _ids(soil), soil_class, _ids(vehicle), gait, _gravity(gravity), int(slip_steps),
        sinkage_max_mm, int(sinkage_steps), float(slope_deg), draught, active_tension,
        int(max_points), _path(soils_file), _path(vehicles_file), model,
    )
    shape = (len(soils_), len(vehicles_), len(slips)) + ((len(sinkages),) if sinkages else ())
    return {
        "soil": soils_,
        "vehicle": vehicles_,
        "gait": gait_,
        "gravity_m_s2": g,
        "gravity_source": g_source,
        "slip": np.asarray(slips),
        "sinkage_m": np.asarray(sinkages) if sinkages else None,
        "drawbar_pull_n": np.asarray(flat).reshape(shape),
    }


def soils(soil_class: Optional[str] = None, *, soils_file: Optional[PathLike] = None) -> list[dict[str, Any]]:
    """The soil database as ``testbed-sim soils --format json`` lists it: one dict per soil
    (cohesion_pa, friction_angle_deg, kc, kphi, n, shear_modulus_k_m, …, source, analogue,
    range), optionally only the members of ``soil_class``."""
    return json.loads(_native.soils_json(soil_class, _path(soils_file)))


def vehicles(*, vehicles_file: Optional[PathLike] = None) -> list[dict[str, Any]]:
    """The vehicle database as ``testbed-sim vehicles --format json`` lists it."""
    return json.loads(_native.vehicles_json(_path(vehicles_file)))


def _ids(ids: Union[str, Sequence[str], None]) -> list[str]:
    if ids is None:
        return []
    return [ids] if isinstance(ids, str) else list(ids)


def _path(p: Optional[PathLike]) -> Optional[str]:
    return None if p is None else os.fspath(p)
