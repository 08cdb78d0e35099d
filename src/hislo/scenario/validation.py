"""Turn pydantic's validation errors into one clear :class:`~hislo.errors.ScenarioError`."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ValidationError

from hislo.errors import ClearanceError, HisloError, ScenarioError, did_you_mean
from hislo.units import unit_of_field


def _model_at(model: type[BaseModel], loc: tuple) -> type[BaseModel] | None:
    """The sub-model class that owns the field at ``loc`` (for typo hints)."""
    current: Any = model
    for part in loc[:-1]:
        fields = getattr(current, "model_fields", {})
        if part not in fields:
            return None
        ann = fields[part].annotation
        current = next((a for a in getattr(ann, "__args__", (ann,))
                        if isinstance(a, type) and issubclass(a, BaseModel)), ann)
    return current if isinstance(current, type) and issubclass(current, BaseModel) else None


def _describe(model: type[BaseModel], err: dict) -> str:
    loc = tuple(p for p in err["loc"] if not isinstance(p, int) or True)
    path = ".".join(str(p) for p in loc) or "(scenario)"
    kind, value = err["type"], err.get("input")
    name = str(loc[-1]) if loc else ""
    if kind == "extra_forbidden":
        owner = _model_at(model, loc)
        hint = did_you_mean(name, owner.model_fields) if owner else ""
        return f"{path}: unknown key; {hint}"
    if kind == "missing":
        return f"{path}: required value missing" + _unit_note(name)
    ctx = err.get("ctx") or {}
    bound = {"greater_than": f"> {ctx.get('gt')}", "greater_than_equal": f">= {ctx.get('ge')}",
             "less_than": f"< {ctx.get('lt')}", "less_than_equal": f"<= {ctx.get('le')}"}
    if kind in bound:
        return f"{path} = {value!r}: must be {bound[kind]}{_unit_suffix(name)}"
    if kind in ("finite_number",):
        return f"{path} = {value!r}: must be a finite number{_unit_suffix(name)}"
    msg = err["msg"].removeprefix("Value error, ")
    return f"{path} = {value!r}: {msg}" if loc and kind != "value_error" or value is not None \
        and not isinstance(value, dict) else f"{path}: {msg}"


def _unit_suffix(name: str) -> str:
    unit = unit_of_field(name)
    return f" {unit}" if unit else ""


def _unit_note(name: str) -> str:
    unit = unit_of_field(name)
    return f" (in {unit})" if unit else ""


def validate(model: type[BaseModel], data: dict, source: str | None = None):
    """Validate ``data`` as ``model``; raise ScenarioError listing every problem."""
    if not isinstance(data, dict):
        raise ScenarioError([f"expected a table of keys, got {type(data).__name__}"], source)
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        for err in exc.errors():
            cause = (err.get("ctx") or {}).get("error")
            if isinstance(cause, ClearanceError):
                raise ClearanceError(str(cause)) from None
        raise ScenarioError([_describe(model, e) for e in exc.errors()], source) from None
    except HisloError as exc:  # a unit error raised inside a validator
        raise ScenarioError([str(exc)], source) from None
