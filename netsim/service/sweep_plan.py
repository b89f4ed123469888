"""A sweep file → the list of its runs, every variant validated before any run starts.

Each run's values are written into a copy of the base document (``sweep_paths``) and the
copy is validated by the base's own loader (the scenario's model and cross-checks, or the
braking case's), so a wrong type, a value out of range or a path that leads nowhere is
reported against the sweep file's line — ``sweep.yaml:12: parameters[0].values:
rolling_stock.emu.… = 'fast': expected a number`` — and nothing runs.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import itertools
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from netsim.errors import MAX_REPORTED, InputError, Problem
from netsim.loading import Document, PathKey, format_path, read_document, validate
from netsim.service.manoeuvre import POSITION, REQUEST, Manoeuvre
from netsim.service.run_task import RunTask, Scalar, run_id
from netsim.service.sweep_format import MAX_RUNS, Sweep
from netsim.service.sweep_paths import PathNotFound, set_path

__all__ = ["OUTAGE", "SweepPlan", "load_sweep"]

#: the parameter name of the N-1 axis: "none" (the base) or the substation out of service
OUTAGE = "outage"


@dataclass(frozen=True)
class _Param:
    path: str
    field: str  # where it is in the sweep file, e.g. "parameters[1].zip[0]"
    line: int | None


#: one point of an axis: (parameter, value) pairs set together
Point = list[tuple[_Param, Scalar]]


@dataclass(frozen=True)
class SweepPlan:
    file: str
    sweep: Sweep
    tasks: tuple[RunTask, ...]

    @property
    def parameter_names(self) -> list[str]:
        return list(self.tasks[0].params) if self.tasks else []


def _axes(sweep: Sweep, doc: Document) -> list[list[Point]]:
    axes: list[list[Point]] = []
    seen: dict[str, str] = {}
    for i, axis in enumerate(sweep.parameters):
        zipped = axis.zip is not None
        columns = []
        for j, p in enumerate(axis.members()):
            where = f"parameters[{i}].zip[{j}]" if zipped else f"parameters[{i}]"
            key: PathKey = ("parameters", i, "zip", j, "path") if zipped else ("parameters", i)
            param = _Param(p.path, where, doc.line_of(key))
            if p.path in seen:
                raise InputError.single(
                    doc.file, f"{where}.path", f"'{p.path}' is varied twice (also {seen[p.path]})",
                    param.line,
                )  # fmt: skip
            seen[p.path] = where
            columns.append([(param, v) for v in p.expand()])
        axes.append([list(point) for point in zip(*columns, strict=True)])
    return axes


def _outage_axis(base: dict[str, Any], doc: Document) -> list[Point]:
    param = _Param(OUTAGE, "study", doc.line_of(("study",)))
    subs = base.get("power_supply", {}).get("substations", [])
    ids = [s["id"] for s in subs if isinstance(s, dict) and s.get("in_service", True) is not False]
    if len(ids) < 2:
        raise InputError.single(
            doc.file, "study", f"an n-1 study needs at least 2 substations in service, got {ids}",
            param.line,
        )  # fmt: skip
    points: list[Point] = [[(param, "none")]]
    return points + [[(param, str(sid))] for sid in ids]


class _Base:
    """The base document and the loader that validates a variant of it."""

    def __init__(self, sweep: Sweep, doc: Document, allow_outside: bool) -> None:
        self.manoeuvre = sweep.study == "braking-manoeuvre"
        path = Path(doc.file).parent / sweep.base
        field = "case" if sweep.study == "braking-curve" else "scenario"
        if not path.is_file():
            raise InputError.single(
                doc.file, field, f"'{sweep.base}' not found (looked for {path})",
                doc.line_of((field,)),
            )  # fmt: skip
        self.build: Callable[[Document], Any]
        if sweep.study == "braking-curve":
            from netsim.traffic.braking.case import case_from_document
            from netsim.traffic.braking.rolling import resolve_rolling_stock

            self.doc = resolve_rolling_stock(read_document(path), base_dir=path.parent)
            self.build = case_from_document
        else:
            from netsim.scenario.load import assemble, scenario_from_document

            self.doc, locate = assemble(read_document(path), allow_outside=allow_outside)
            self.build = lambda d: scenario_from_document(d, locate)
        self.sweep_file = doc.file
        self.build(self.doc)  # the base itself must be valid (its own file's errors)

    def apply(self, point: Point) -> tuple[Document, dict[str, PathKey]]:
        """A copy of the base with ``point``'s values written in, and where each went."""
        data = copy.deepcopy(self.doc.data)
        keys: dict[str, PathKey] = {}
        for param, value in point:
            path, written = param.path, value
            if self.manoeuvre and param.path in (REQUEST, POSITION):
                ok = isinstance(value, int | float) and not isinstance(value, bool)
                low_ok = ok and (float(value) > 0 if param.path == REQUEST else float(value) >= 0)
                if not (low_ok and float(value) <= 1):
                    bounds = "(0, 1]" if param.path == REQUEST else "[0, 1]"
                    raise InputError.single(
                        self.sweep_file, f"{param.field}.values",
                        f"{param.path} = {value!r}: expected a number in {bounds}", param.line,
                    )  # fmt: skip
                continue  # not a field of the scenario: the manoeuvre's own
            if param.path == OUTAGE:
                if value == "none":
                    continue
                path, written = f"power_supply.substations.{value}.in_service", False
            try:
                keys[param.path] = set_path(data, path, written)
            except PathNotFound as exc:
                raise InputError.single(
                    self.sweep_file, f"{param.field}.path", str(exc), param.line
                ) from None
        return Document(self.doc.file, data, self.doc.lines), keys


def _covers(key: PathKey | None, problem_path: str) -> bool:
    """Whether a validation problem at ``problem_path`` is about the field at ``key``."""
    if key is None:
        return False
    where = format_path(key)
    return problem_path == where or problem_path.startswith((f"{where}.", f"{where}["))


def _variant_error(
    exc: InputError,
    point: Point,
    keys: dict[str, PathKey],
    file: str,
    said: set[tuple[str, str]],
) -> list[Problem]:
    """The problems of an invalid variant, each on the parameter it is about (once per
    defect in ``said``, not once per value)."""
    out: list[Problem] = []
    for problem in exc.problems:
        culprit = next((p for p, _ in point if _covers(keys.get(p.path), problem.path)), None)
        if culprit is not None:
            if (culprit.field, problem.message) in said:
                continue  # the same defect for another value
            said.add((culprit.field, problem.message))
            value = dict((p.path, v) for p, v in point)[culprit.path]
            message = f"{culprit.path} = {value!r}: {problem.message}"
            out.append(Problem(file, f"{culprit.field}.values", message, culprit.line))
        else:
            run = ", ".join(f"{p.path}={v!r}" for p, v in point)
            out.append(Problem(file, "parameters", f"the run {run} is invalid: {problem}"))
    return out


def _manoeuvre(
    sweep: Sweep, scenario: Any, params: dict[str, Scalar], *, step_s: float | None
) -> dict[str, Any]:
    """The run's manoeuvre (as a dict of :class:`Manoeuvre` fields and its two parameters):
    the span's chainages from the variant's substations; ``ValueError`` if they are wrong."""
    spec = sweep.manoeuvre
    assert spec is not None
    for name in (REQUEST, POSITION):
        if name not in params:
            raise ValueError(f"a braking-manoeuvre study varies '{name}' (a parameter)")
    where = {s.id: s.chainage_m for s in scenario.power_supply.substations}
    for sid in (spec.span.start, spec.span.to):
        if sid not in where:
            raise ValueError(f"span: no substation {sid!r}; known: {', '.join(where)}")
    if spec.rolling_stock not in scenario.rolling_stock:
        raise ValueError(f"no rolling stock {spec.rolling_stock!r} in the scenario")
    if spec.track not in scenario.line.track_ids():
        raise ValueError(f"no track {spec.track!r} in the scenario")
    m = Manoeuvre(
        rolling_stock=spec.rolling_stock,
        track=spec.track,
        span_from_m=float(where[spec.span.start]),
        span_to_m=float(where[spec.span.to]),
        start_m=spec.start_m,
        target_speed_m_per_s=spec.target_speed_m_per_s,
        step_s=0.5 if step_s is None else step_s,
        max_duration_s=spec.max_duration_s,
        reversible_substations=spec.reversible_substations,
    )
    return {**dataclasses.asdict(m), REQUEST: params[REQUEST], POSITION: params[POSITION]}


def load_sweep(path: str | Path, *, allow_outside: bool = False) -> SweepPlan:
    """Read a sweep file and expand it into validated runs; ``InputError`` (naming the
    sweep file's field and line) on any problem, before anything runs."""
    doc = read_document(path)
    sweep = validate(Sweep, doc)
    base = _Base(sweep, doc, allow_outside)
    axes = _axes(sweep, doc)
    if sweep.study == "n-1":
        axes.insert(0, _outage_axis(base.doc.data, doc))
    total = 1
    for axis in axes:
        total *= len(axis)
    if total > MAX_RUNS:
        raise InputError.single(
            doc.file, "parameters", f"expands to {total:,} runs, more than {MAX_RUNS:,}"
        )
    settings = {
        "from_s": sweep.window.start if sweep.window else None,
        "until_s": sweep.window.until if sweep.window else None,
        "step_s": sweep.step_s,
        "power": sweep.power,
    }
    tasks: list[RunTask] = []
    problems: list[Problem] = []
    said: set[tuple[str, str]] = set()
    for combo in itertools.product(*axes):
        point: Point = [pair for part in combo for pair in part]
        variant, keys = base.apply(point)
        try:
            built = base.build(variant)
        except InputError as exc:
            new = _variant_error(exc, point, keys, doc.file, said)
            problems.extend(q for q in new if q not in problems)
            if len(problems) >= MAX_REPORTED:
                break
            continue
        params = {p.path: v for p, v in point}
        extra: dict[str, Any] = {}
        text = built.model_dump_json()
        if sweep.manoeuvre is not None:
            try:
                extra["manoeuvre"] = _manoeuvre(sweep, built, params, step_s=sweep.step_s)
            except ValueError as exc:
                raise InputError.single(
                    doc.file, "manoeuvre", str(exc), doc.line_of(("manoeuvre",))
                ) from None
            text += repr(sorted(extra["manoeuvre"].items()))
        sha = hashlib.sha256(text.encode()).hexdigest()
        is_case = sweep.study == "braking-curve"
        tasks.append(
            RunTask(
                run_id=run_id(sweep.study, params, settings),
                study=sweep.study,
                params=params,
                input_sha256=sha,
                scenario=None if is_case else built,
                case=built if is_case else None,
                start_s=settings["from_s"],
                end_s=settings["until_s"],
                step_s=sweep.step_s,
                power=sweep.power,
                extra=extra,
            )
        )
    if problems:
        raise InputError(problems)
    return SweepPlan(doc.file, sweep, tuple(tasks))
