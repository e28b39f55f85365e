"""Round-off shown as 0: the display rule of the tables (CSV), the report page and the
figures made from them (the command line's lines print largest values, probabilities and
frequencies, which are never round-off of their own scale).

A computed value that is zero in exact arithmetic (a force or deflection zero by
symmetry, the derivative of j with respect to a product of inertia that does not enter
it) comes out of floating point as a few ulps of the numbers it was computed from:
``-1.6e-14 N`` beside forces of 400 N, ``7e-17`` per kg m^2 beside derivatives of 0.1.
Printed as such it reads as a result. The rule: a value whose magnitude is below
:data:`ROUND_OFF` times the largest magnitude of its own quantity (:func:`round_off_zeroed`,
``groups``: e.g. every force of a table, every derivative of one output with respect to
parameters of one unit) is shown as ``0``. ``summary.json`` and the results in memory
keep every value as computed: nothing is lost, only the display says 0.

:data:`ROUND_OFF` is ``1e4`` times the machine epsilon, about ``2.2e-12``. Measured: a
mount load of ``inline4-optimize`` that is zero by symmetry comes out at ``4.4e-13`` of
its table's largest force, above ``1e3`` epsilon and below this floor; the
derivatives of j with respect to the crankshaft's products of inertia in the bundled
sensitivity are ``2e-16`` to ``7e-14`` of their group's largest. A value ``2e-12`` of its
quantity's largest (1e-9 N beside 400 N) is below anything a mount engineer reads off a
table, and below the accuracy of every computation that fills one (the forced responses'
is 1e-8 to 1e-10 relative), so that it is noise whichever side of the floor it falls:
a smooth series of such values (the order-12 forces of the bundled single cylinder,
1.7e-9 to 1e-8 N beside 788 N) may be written 0 at one speed and as computed at the next.
A rule that knew each computation's own error would draw the line higher and cleaner;
this one only removes what is certainly round-off.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ROUND_OFF", "round_off_zeroed", "sensitivity_rows_shown", "quantile_rows_shown",
           "table_shown", "column_quantity", "phase_column", "PHYSICAL_SUFFIXES",
           "FRACTION_PREFIXES"]

#: Column-name suffixes of the quantities whose round-off every table shows as 0, each
#: suffix one quantity of its table (longest first: ``_N_m`` is a moment, not a length):
#: forces, moments, lengths, angles in rad and in degrees (phases among them).
PHYSICAL_SUFFIXES = ("_N_m", "_N", "_m", "_rad", "_deg")

#: Column-name prefixes of dimensionless quantities of a known scale, each one quantity:
#: the modes' kinetic-energy fractions (0 to 1).
FRACTION_PREFIXES = ("energy_",)

#: Relative floor below which a value is round-off of its quantity's scale (module
#: docstring): 1e4 machine epsilons.
ROUND_OFF = 1e4 * float(np.finfo(float).eps)


def round_off_zeroed(values, groups=None, scale: float = 0.0) -> np.ndarray:
    """A copy of ``values`` with every finite entry below :data:`ROUND_OFF` times the
    largest finite magnitude of its group set to 0 (NaN and infinities kept).

    Parameters
    ----------
    values : array_like of float, any shape
    groups : array_like of str or int, the shape of ``values``, optional
        The quantity each entry belongs to; None: all one quantity.
    scale : float, optional
        A magnitude of the quantity that ``values`` do not hold (the largest sample of a
        time history whose mean they are): each group's largest is at least this.

    Examples
    --------
    >>> round_off_zeroed([400.0, -1.6e-14, 3.0]).tolist()
    [400.0, 0.0, 3.0]
    >>> round_off_zeroed([1e-14, 1.0, 2e-15], groups=["a", "b", "a"]).tolist()
    [1e-14, 1.0, 2e-15]
    """
    v = np.array(values, dtype=float)
    flat = v.reshape(-1)
    labels = (np.zeros(flat.size, dtype=int) if groups is None
              else np.asarray(groups).reshape(-1))
    if labels.size != flat.size:
        raise ValueError(f"groups has {labels.size} entries, values {flat.size}")
    mag = np.abs(flat)
    finite = np.isfinite(mag)
    for g in dict.fromkeys(labels.tolist()):
        member = (labels == g) & finite
        if member.any():
            flat[member & (mag < ROUND_OFF * max(mag[member].max(), scale))] = 0.0
    return v


def _column(rows: list[dict], key: str, group) -> list:
    """``rows[key]`` with round-off shown as 0 within each ``group(row)`` (None kept)."""
    idx = [i for i, r in enumerate(rows) if r.get(key) is not None]
    shown = round_off_zeroed([rows[i][key] for i in idx], [group(rows[i]) for i in idx])
    out = [r.get(key) for r in rows]
    for i, x in zip(idx, shown.tolist(), strict=True):
        out[i] = x
    return out


def _where(r: dict) -> str:
    return "|".join(f"{k}={r[k]}" for k in ("speed_hz", "mode", "load_case", "mount", "axis")
                    if r.get(k) is not None)


def sensitivity_rows_shown(rows: list[dict]) -> list[dict]:
    """The rows of ``kind: sensitivity`` (``summary.json``'s ``sensitivities``) as the
    tables show them: an output's ``value`` as 0 where it is round-off among the values
    of that output (every mount, axis and load case of ``static_deflection`` together),
    its elasticity then undefined (None: ``p / y`` of a round-off ``y`` is no number);
    a ``derivative`` as 0 where it is round-off among the derivatives of the same output
    (and speed, mode, mount, ...) with respect to parameters of the same unit; an
    ``elasticity`` as 0 where it is round-off among that output's elasticities."""
    value = _column(rows, "value", lambda r: f"{r['output']}|{r.get('output_unit')}")
    deriv = _column(rows, "derivative",
                    lambda r: f"{r['output']}|{_where(r)}|{r.get('parameter_unit')}")
    el = _column(rows, "elasticity", lambda r: f"{r['output']}|{_where(r)}")
    out = []
    for r, v, d, e in zip(rows, value, deriv, el, strict=True):
        zeroed = v == 0 and r.get("value") not in (0, None)
        out.append(r | {"value": v, "derivative": d, "elasticity": None if zeroed else e})
    return out


#: The statistics of a quantile row of ``kind: robustness``, all in the row's unit.
_STATS = ("nominal", "mean", "std", "min", "max")


def quantile_rows_shown(rows: list[dict]) -> list[dict]:
    """The quantile rows of ``kind: robustness`` as the tables show them: each statistic
    (nominal, mean, std, min, the quantiles, max) as 0 where it is round-off among every
    statistic of the same output (e.g. all static deflections together)."""
    keys = [k for k in (rows[0] if rows else {}) if k in _STATS or
            (k.startswith("q") and k[1:].isdigit())]
    values = [[r[k] for k in keys] for r in rows]
    groups = [[f"{r['output']}|{r['unit']}"] * len(keys) for r in rows]
    shown = round_off_zeroed(values, groups) if rows and keys else np.zeros((0, 0))
    return [r | dict(zip(keys, s.tolist(), strict=True)) for r, s in zip(rows, shown,
                                                                         strict=False)]


def column_quantity(name: str) -> str | None:
    """The quantity of a column (one of :data:`PHYSICAL_SUFFIXES` or
    :data:`FRACTION_PREFIXES`), or None: a rate (``_N_per_m``, ``_N_s_per_m``: a
    stiffness or damping swept over, not a force or a length) is none of them, nor is
    any other dimensionless column (multipliers, error estimates)."""
    if "_per_" in name:
        return None
    prefix = next((x for x in FRACTION_PREFIXES if name.startswith(x)), None)
    if prefix is not None:
        return prefix
    return next((x for x in PHYSICAL_SUFFIXES if name.endswith(x)), None)


def phase_column(name: str, columns: list) -> int | None:
    """The index of the phase column of amplitude column ``name`` (``mount1_x_N`` ->
    ``mount1_phase_x_deg``, ``free_force_x_N`` -> ``free_force_phase_x_deg``), or None."""
    head, sep, tail = name.rpartition("_")
    stem, _, axis = head.rpartition("_")
    if not sep or not stem:
        return None
    phase = f"{stem}_phase_{axis}_deg"
    return columns.index(phase) if phase in columns else None


def table_shown(table):
    """``table`` (a :class:`~enginemount.report.tables.Table`) as the files and the page
    show it: in its force columns (``_N``), moment columns (``_N_m``), length columns
    (``_m``), angle columns (``_rad``, ``_deg``) and energy fractions (``energy_``),
    each one quantity of the table, round-off shown as 0 (a
    force zero by symmetry beside forces of 400 N: ``-5.2e-15 N`` is written 0), and the
    phase of an amplitude written 0 is written 0 too (a phase of nothing is no number;
    ``kind: balance`` writes its zero amplitudes' phases 0 the same way). Other columns
    (speeds, times, multipliers, error estimates, rates) are kept. A negative zero of
    these columns is written 0."""
    from enginemount.report.tables import Table

    cols = [(k, column_quantity(str(c))) for k, c in enumerate(table.columns)]
    cols = [(k, g) for k, g in cols if g is not None]
    if not cols or not table.rows:
        return table
    cells = [(i, k, g) for i, row in enumerate(table.rows) for k, g in cols
             if isinstance(row[k], float)]
    if not cells:
        return table
    shown = round_off_zeroed([table.rows[i][k] for i, k, _ in cells], [g for *_, g in cells])
    rows = [list(r) for r in table.rows]
    columns = [str(c) for c in table.columns]
    phases = []
    for (i, k, _), x in zip(cells, shown.tolist(), strict=True):
        if x == 0.0 and rows[i][k] != 0.0:
            phases.append((i, phase_column(columns[k], columns)))
        rows[i][k] = x + 0.0                           # -0.0 -> 0.0
    for i, phase in phases:                            # after every cell: the phases too
        if phase is not None and isinstance(rows[i][phase], float):
            rows[i][phase] = 0.0
    return Table(table.columns, rows)
