"""Model data files: the shipped CAT 793D (priors and calibrated overlay) or a user's file."""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from pathlib import Path

from hislo.errors import DataFileError, InputError
from hislo.vibration.multibody import MultibodyModel, apply_overrides, model_from_dict, read_toml

SHIPPED = {"cat-793d": ("cat_793d.toml", "cat_793d_calibration.toml")}
"""Shipped models: name -> (model file, calibration overlay) in hislo/data/vibration/."""


def data_path(filename: str) -> Path:
    """Path of a file in the package's ``data/vibration`` folder."""
    return Path(str(resources.files("hislo") / "data" / "vibration" / filename))


def load_model(name_or_path: str | Path = "cat-793d", calibrated: bool = True) -> MultibodyModel:
    """Load a multibody model.

    Parameters
    ----------
    name_or_path : str or Path
        ``"cat-793d"`` (shipped) or the path of a model TOML file.
    calibrated : bool
        For a shipped model, apply its calibration overlay (fitted to Aouad & Frimpong 2013,
        Table 5.4; see :mod:`hislo.vibration.calibrate`). False gives the prior estimates.
    """
    key = str(name_or_path)
    if key in SHIPPED:
        return _shipped(key, calibrated)
    path = Path(name_or_path)
    if path.suffix != ".toml":
        raise InputError("model", key, "'cat-793d' or the path of a .toml model file")
    return model_from_dict(read_toml(path), str(path))


@lru_cache(maxsize=8)
def _shipped(key: str, calibrated: bool) -> MultibodyModel:
    model_file, overlay = SHIPPED[key]
    data = read_toml(data_path(model_file))
    if calibrated:
        path = data_path(overlay)
        if path.exists():
            cal = read_toml(path)
            if "parameters" not in cal:
                raise DataFileError(f"{path}: missing [parameters] table")
            params = {(k if "." in k else f"model.{k}"): v for k, v in cal["parameters"].items()}
            data = apply_overrides(data, params, str(path))
    return model_from_dict(data, model_file)


def calibration_info(key: str = "cat-793d") -> dict:
    """The ``[calibration]`` table of a shipped model's overlay (targets, window, pulse)."""
    path = data_path(SHIPPED[key][1])
    return read_toml(path).get("calibration", {}) if path.exists() else {}
