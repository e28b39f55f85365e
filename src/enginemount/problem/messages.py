"""From pydantic's validation errors to one :class:`~enginemount.errors.ProblemError`
naming the key path, with a suggestion for a misspelt key."""

from __future__ import annotations

import difflib

from pydantic import ValidationError

from enginemount.errors import ProblemError

__all__ = ["validate", "suggest_key", "in_typed_units"]


def _loc(prefix: str, loc) -> str:
    out = prefix
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif "[" in part or part.endswith("Spec"):   # pydantic's union-member tags
            continue
        else:
            out += f".{part}" if out else str(part)
    return out


def _message(err, model) -> str:
    kind, value = err["type"], err.get("input")
    ctx = err.get("ctx", {})
    if kind == "extra_forbidden":
        return "unknown key"
    if kind == "missing":
        return "missing required key"
    if kind in ("float_type", "int_type", "int_from_float"):
        want = "an integer" if kind.startswith("int") else "a number"
        return f"must be {want}, got {type(value).__name__} {value!r}"
    if kind == "finite_number":
        return f"must be finite, got {value}"
    if kind in ("greater_than", "greater_than_equal", "less_than_equal", "less_than"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<",
              "less_than_equal": "<="}[kind]
        bound = next(iter(ctx.values()))
        return f"must be {op} {bound}, got {value!r}"
    if kind == "literal_error":
        return f"must be {ctx.get('expected')}, got {value!r}"
    if kind in ("list_type", "dict_type", "model_type", "model_attributes_type"):
        want = "a list" if kind == "list_type" else "a mapping"
        return f"must be {want}, got {type(value).__name__}"
    if kind == "string_type":
        return f"must be a string, got {type(value).__name__} {value!r}"
    if kind == "bool_type":
        return f"must be true or false, got {value!r}"
    if kind in ("too_short", "too_long"):
        n = ctx.get("min_length" if kind == "too_short" else "max_length")
        if kind == "too_short" and n == 1:
            return "must not be empty"
        word = "at least" if kind == "too_short" else "at most"
        return f"must have {word} {n} entries, got {ctx.get('actual_length')}"
    if kind == "value_error":
        return str(ctx.get("error", err["msg"]))
    return err["msg"]


def suggest_key(path: str, model) -> str:
    """'; did you mean ...?' for a misspelt last key of ``path``, or ''."""
    key = path.rsplit(".", 1)[-1]
    fields = list(getattr(model, "model_fields", {}))
    close = difflib.get_close_matches(key, fields, n=1)
    return f"; did you mean {close[0]!r}?" if close else ""


def validate(model, data, prefix: str, context=None):
    """``model.model_validate(data, context=context)``; the first error as a
    :class:`ProblemError` at ``prefix`` (a validator's own ProblemError passes
    through)."""
    try:
        return model.model_validate(data, context=context)
    except ValidationError as exc:
        errors = exc.errors()
        # Prefer the most specific error in a union (the deepest location).
        err = max(errors, key=lambda e: (len(e["loc"]), not e["type"].endswith("_type")))
        if any(e["type"] == "extra_forbidden" for e in errors):
            err = next(e for e in errors if e["type"] == "extra_forbidden")
        path = _loc(prefix, err["loc"])
        msg = _message(err, model)
        if err["type"] == "extra_forbidden":
            sub = model
            for part in err["loc"][:-1]:
                ann = getattr(sub, "model_fields", {}).get(part)
                sub = getattr(ann, "annotation", None) if ann else sub
                sub = getattr(sub, "__args__", [sub])[0] if hasattr(sub, "__args__") else sub
            msg += suggest_key(path, sub)
        raise ProblemError(path, msg) from None




def in_typed_units(exc: ProblemError, source) -> ProblemError:
    """``exc`` with the value it quotes in the unit the user typed at its key: a step
    written ``-40 rpm`` is reported as ``got -40 rpm``, not as the ``-0.666667`` Hz it
    was converted to. ``exc`` itself where the key holds a plain number (already in the
    key's SI unit, as the message says it) or the message does not quote the value."""
    from enginemount.problem.units import raw_at, typed_unit, unit_of_parameter

    raw = raw_at(source, exc.path) if isinstance(source, dict) and exc.path else None
    unit = unit_of_parameter(exc.path) if typed_unit(raw) is not None else None
    if unit is None:
        return exc
    from enginemount.problem.units import parse_quantity

    try:
        value = parse_quantity(raw, *unit, exc.path)
    except ProblemError:
        return exc                  # the text itself is the mistake: its message says so
    for text in (repr(value), f"{value:g}", repr(int(value)) if value == int(value) else None):
        if text and f"got {text}" in exc.message:
            return ProblemError(exc.path, exc.message.replace(f"got {text}",
                                                              f"got {raw.strip()}", 1))
    return exc
