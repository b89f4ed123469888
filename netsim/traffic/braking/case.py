"""The braking case file: a validated model of one braking-distance problem.

``load_case(path)`` reads YAML/JSON, validates it field by field (unknown keys,
missing keys, bounds, table shapes) and then checks the case as a whole: tables must
cover the speeds the case brakes through, and the net braking force must stay
positive (on a steep enough descent the train cannot stop). Every problem is an
:class:`~netsim.errors.InputError` naming file, line and field. The case format is
documented key by key in docs/braking.md.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal, Self

import numpy as np
from pydantic import Field, ValidationInfo, field_validator, model_validator

from netsim.errors import InputError, Problem
from netsim.loading import Document, StrictModel, read_document, validate
from netsim.quantities import MAX_SPEED_KMH, Duration, ForceN, Mass, Speed, SpeedOrZero
from netsim.traffic.braking.curves import Curve
from netsim.traffic.braking.friction import friction_curve
from netsim.traffic.braking.preparation import preparation_time_s
from netsim.traffic.braking.resistance import resistance_curve
from netsim.traffic.braking.rolling import resolve_rolling_stock

__all__ = [
    "BrakingCase",
    "DavisSpec",
    "FrictionSpec",
    "PlotSpec",
    "ResistanceSpec",
    "RollingStockRef",
    "SimulationSpec",
    "case_friction",
    "case_from_document",
    "case_resistance",
    "check_case",
    "load_case",
    "specific_force_n_per_kn",
]

Table = list[list[float]]
#: a specific force (N/kN): 1000 N/kN is the train's weight (1 g)
MAX_SPECIFIC_FORCE_N_PER_KN = 1000.0
#: the width of a speed interval, km/h: from 0.1 km/h (at most 6000 intervals from 600 km/h)
SpeedStep = Annotated[float, Field(ge=0.1, le=MAX_SPEED_KMH)]


def _check_rows(
    rows: Table, *, what: str, low: float, high: float | None, low_inclusive: bool = False
) -> Table:
    """Rows ``[speed_kmh, value]``: ≥ 2, speeds ≥ 0 and strictly increasing, values in range."""
    if len(rows) < 2:
        raise ValueError(f"needs at least two [v_kmh, {what}] rows")
    for k, row in enumerate(rows):
        if len(row) != 2:
            raise ValueError(f"row {k} must be [v_kmh, {what}], got {len(row)} numbers")
        if not all(np.isfinite(row)):
            raise ValueError(f"row {k} has a non-finite number")
    for k in range(1, len(rows)):
        if rows[k][0] <= rows[k - 1][0]:
            raise ValueError(
                f"speeds must increase ({rows[k][0]:g} km/h after {rows[k - 1][0]:g} km/h, row {k})"
            )
    if rows[0][0] < 0:
        raise ValueError(f"speeds must be ≥ 0 km/h, got {rows[0][0]:g}")
    if rows[-1][0] > MAX_SPEED_KMH:
        raise ValueError(f"speeds must be ≤ {MAX_SPEED_KMH:g} km/h, got {rows[-1][0]:g}")
    for k, (v, value) in enumerate(rows):
        lower_ok = value >= low if low_inclusive else value > low
        if not (lower_ok and (high is None or value < high)):
            opening = "[" if low_inclusive else "("
            bound = f"in {opening}{low:g}, {high:g})" if high is not None else f"≥ {low:g}"
            raise ValueError(f"{what} must be {bound}, got {value:g} at {v:g} km/h (row {k})")
    return rows


def _bare_table(data: Any) -> Any:
    """Accept ``friction: [[v, phi], ...]`` as shorthand for ``friction: {table: [...]}``."""
    return {"table": data} if isinstance(data, list) else data


class FrictionSpec(StrictModel):
    """Brake-block friction φ_kh(v): ``formula: seed001`` or ``table: [[v_kmh, phi], ...]``."""

    formula: Literal["seed001"] | None = None
    table: Table | None = None

    _shorthand = model_validator(mode="before")(_bare_table)

    @field_validator("table")
    @classmethod
    def _table(cls, rows: Table | None) -> Table | None:
        return None if rows is None else _check_rows(rows, what="friction", low=0.0, high=1.0)

    @model_validator(mode="after")
    def _one_source(self) -> Self:
        if (self.formula is None) == (self.table is None):
            raise ValueError(
                "give exactly one of 'formula: seed001' or 'table: [[v_kmh, phi], ...]'"
            )
        return self


class DavisSpec(StrictModel):
    """Whole-train running resistance R(v) = A + B·v + C·v², R in N, v in m/s."""

    a_n: ForceN
    b_n_per_m_per_s: ForceN
    c_n_per_m_per_s2: ForceN


class ResistanceSpec(StrictModel):
    """Running resistance w_os(v) in N/kN: ``formula: seed001`` + ``car_mass_t``, a table,
    or ``davis`` coefficients of the whole train (converted with ``mass_t``)."""

    formula: Literal["seed001"] | None = None
    car_mass_t: Mass | None = None
    table: Table | None = None
    davis: DavisSpec | None = None

    _shorthand = model_validator(mode="before")(_bare_table)

    @field_validator("table")
    @classmethod
    def _table(cls, rows: Table | None) -> Table | None:
        return (
            None
            if rows is None
            else _check_rows(
                rows,
                what="w_n_per_kn",
                low=0.0,
                high=MAX_SPECIFIC_FORCE_N_PER_KN,
                low_inclusive=True,
            )
        )

    @model_validator(mode="after")
    def _one_source(self) -> Self:
        given = [self.formula, self.table, self.davis]
        if sum(x is not None for x in given) != 1:
            raise ValueError(
                "give exactly one of 'formula: seed001' (with car_mass_t), "
                "'table: [[v_kmh, w], ...]' or 'davis: {a_n, b_n_per_m_per_s, c_n_per_m_per_s2}'"
            )
        if self.formula is not None and self.car_mass_t is None:
            raise ValueError("formula seed001 needs car_mass_t (mass of one car in t)")
        return self


class SimulationSpec(StrictModel):
    """Options of ``method: simulation``."""

    time_step_s: Annotated[float, Field(ge=1e-3, le=1.0)] = 0.01
    #: linear rise of the brake force after t_h (0: all at once, as seed 001 assumes)
    brake_build_up_s: Annotated[float, Field(ge=0, le=60.0)] = 0.0


class PlotSpec(StrictModel):
    """What ``--plot`` draws: curves for each rotating-mass factor over initial speeds."""

    rotating_mass_factors: list[Annotated[float, Field(ge=1.0, le=3.0)]] = Field(
        default_factory=list
    )
    min_kmh: Speed = 20.0
    step_kmh: SpeedStep = 10.0


class RollingStockRef(StrictModel):
    """A rolling stock of a scenario file (path relative to the case file)."""

    scenario: str
    id: str


class BrakingCase(StrictModel):
    """One braking problem (seed 001's method or a time-stepped simulation)."""

    name: str | None = None
    method: Literal["interval", "simulation"] = "interval"
    rolling_stock: RollingStockRef | None = None
    mass_t: Mass
    rotating_mass_factor: Annotated[float, Field(ge=1.0, le=3.0)]
    xi: (
        Annotated[
            float,
            Field(
                ge=10.0,
                le=300.0,
                description="the method's ξ, km/h² per unit deceleration force (default "
                "127/(1+γ), 42–127 for γ in its range)",
            ),
        ]
        | None
    ) = None
    braking_ratio: Annotated[float, Field(gt=0, le=3.0)]
    gradient_permille: Annotated[float, Field(ge=-100.0, le=100.0)]
    from_kmh: Annotated[float, Field(gt=0, le=600.0)]
    to_kmh: SpeedOrZero = 0.0
    step_kmh: SpeedStep = 10.0
    evaluate_at: Literal["upper", "mean", "lower"] = "upper"
    brake_type: Literal["electropneumatic", "pneumatic", "freight_pneumatic"]
    axles: Annotated[int, Field(gt=0, le=5000)] | None = Field(default=None, validate_default=True)
    auto_stop: bool = False
    preparation_time_s: Duration | None = None
    include_preparation: bool = True
    friction: FrictionSpec
    resistance: ResistanceSpec
    simulation: SimulationSpec = SimulationSpec()
    plot: PlotSpec = PlotSpec()

    @field_validator("to_kmh")
    @classmethod
    def _below_start(cls, to_kmh: float, info: ValidationInfo) -> float:
        start = info.data.get("from_kmh")
        if start is not None and not to_kmh < start:
            raise ValueError(
                f"from_kmh ({start:g}) must be greater than to_kmh ({to_kmh:g}): "
                "braking lowers the speed"
            )
        return to_kmh

    @field_validator("axles")
    @classmethod
    def _axles_for_freight(cls, axles: int | None, info: ValidationInfo) -> int | None:
        if info.data.get("brake_type") == "freight_pneumatic" and axles is None:
            raise ValueError(
                "brake_type freight_pneumatic needs the number of axles (train length)"
            )
        return axles


def case_friction(case: BrakingCase) -> Curve:
    return friction_curve(formula=case.friction.formula, table=case.friction.table)


def case_resistance(case: BrakingCase) -> Curve:
    spec = case.resistance
    davis = spec.davis
    return resistance_curve(
        formula=spec.formula,
        car_mass_t=spec.car_mass_t,
        table=spec.table,
        davis=None if davis is None else (davis.a_n, davis.b_n_per_m_per_s, davis.c_n_per_m_per_s2),
        mass_t=case.mass_t,
    )


def specific_force_n_per_kn(
    speed_kmh: np.ndarray, case: BrakingCase, *, friction: Curve, resistance: Curve
) -> np.ndarray:
    """Net decelerating specific force with brakes on: 1000·φ·ϑ + w + i (N/kN)."""
    v = np.asarray(speed_kmh, dtype=np.float64)
    brake = 1000.0 * friction(v) * case.braking_ratio
    return np.asarray(brake + resistance(v) + case.gradient_permille, dtype=np.float64)


def _coverage(case: BrakingCase) -> list[tuple[str, str]]:
    out = []
    for key, table in (("friction", case.friction.table), ("resistance", case.resistance.table)):
        if table is None:
            continue
        low, high = table[0][0], table[-1][0]
        if low > case.to_kmh or high < case.from_kmh:
            out.append(
                (
                    f"{key}.table",
                    f"covers {low:g}–{high:g} km/h, but the case brakes from {case.from_kmh:g} "
                    f"to {case.to_kmh:g} km/h; extend the table",
                )
            )
    return out


def _stopping(case: BrakingCase) -> list[tuple[str, str]]:
    """The net braking force must be positive over the whole speed range."""
    friction, resistance = case_friction(case), case_resistance(case)
    speeds = np.linspace(case.to_kmh, case.from_kmh, 801)
    force = specific_force_n_per_kn(speeds, case, friction=friction, resistance=resistance)
    if np.all(force > 0.0):
        return []
    k = int(np.argmin(force))
    v = float(speeds[k])
    brake = 1000.0 * float(friction(np.array([v]))[0]) * case.braking_ratio
    w = float(resistance(np.array([v]))[0])
    return [
        (
            "gradient_permille",
            f"the train cannot stop: at {v:.0f} km/h the net braking force is "
            f"{force[k]:.2f} N/kN ≤ 0 (brakes {brake:.2f} + resistance {w:.2f} + gradient "
            f"{case.gradient_permille:g}); the descent is too steep for this braking ratio",
        )
    ]


def _preparation(case: BrakingCase) -> list[tuple[str, str]]:
    if not case.include_preparation or case.preparation_time_s is not None:
        return []
    phi = float(case_friction(case)(np.array([case.from_kmh]))[0])
    try:
        preparation_time_s(
            case.brake_type,
            gradient_permille=case.gradient_permille,
            specific_brake_force_n_per_kn=1000.0 * phi * case.braking_ratio,
            axles=case.axles,
            auto_stop=case.auto_stop,
        )
    except ValueError as exc:
        return [("brake_type", f"{exc}; give preparation_time_s instead")]
    return []


def check_case(case: BrakingCase) -> list[tuple[str, str]]:
    """Whole-case checks after field validation: ``[(field path, message), ...]``."""
    problems = _coverage(case)
    if problems:
        return problems
    return _stopping(case) + _preparation(case)


def load_case(path: str | Path, *, display: str | None = None) -> BrakingCase:
    """Read and validate a braking case file; raise :class:`InputError` on any problem."""
    doc: Document = read_document(path, display=display)
    doc = resolve_rolling_stock(doc, base_dir=Path(path).parent)
    return case_from_document(doc)


def case_from_document(doc: Document) -> BrakingCase:
    """Validate and check a braking case document whose rolling stock is resolved (a file's,
    or a copy with fields changed: the sweeps' variants)."""
    case = validate(BrakingCase, doc)
    problems = check_case(case)
    if problems:
        raise InputError(
            Problem(doc.file, where, message, doc.line_of(tuple(where.split("."))))
            for where, message in problems
        )
    return case
