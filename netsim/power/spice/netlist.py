"""The compiled circuit: elements, the active-set state and the netlist text for ngspice."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from netsim.power.spice.sources import S_DIS, S_OFF, S_ON, Source, source_lines

__all__ = ["CAPPED", "FREE", "NGSPICE_OPTIONS", "OFF", "Nodes", "Resistor", "Source",
           "SpiceNetlist", "SpiceState", "Train"]  # fmt: skip

#: Newton tolerances handed to ngspice, tightest first: its defaults (reltol 1e-3) are far
#: too loose for a cross-check. Near-zero segments (two points a few metres apart) make the
#: tightest setting unreachable in floating point; then the next one is tried. Newton's
#: last step is quadratic, so even reltol=1e-9 leaves errors far below 1e-9; the achieved
#: accuracy is measured, not assumed (``ngspice_residual_a`` in the result).
NGSPICE_OPTIONS = (
    "reltol=1e-12 vntol=1e-9 abstol=1e-9 itl1=500",
    "reltol=1e-10 vntol=1e-7 abstol=1e-6 itl1=500",
    "reltol=1e-9 vntol=1e-6 abstol=1e-6 itl1=1000",
)
#: Constant-power sources divide by max(V, floor): keeps Newton away from V = 0; an answer
#: below the floor is reported as voltage collapse, never returned.
FLOOR_FRACTION = 0.05
#: Conductance (S) of the regen cap in the behavioural predictor: V may overshoot Umax by
#: at most |P| / (Umax * KNEE_S) there (~1 V for 4 MW); the exact circuits remove it.
KNEE_S = 1e3


@dataclass(frozen=True, slots=True)
class Train:
    id: str
    cat: str
    rail: str
    power_w: float
    max_voltage_v: float
    # low-voltage limitation of a consuming train: share of its power vs voltage, linear
    # between the points, end values outside; () = none
    limit_v: tuple[float, ...]
    limit_f: tuple[float, ...]
    fed: bool  # False: in a section without any source (not in the circuit)
    requested_w: float = 0.0  # as asked; power_w is what the line is asked for, after
    onboard_w: float = 0.0  # the regeneration absorbed by on-board storage first


@dataclass(frozen=True, slots=True)
class Resistor:
    a: str
    b: str
    ohm: float
    layer: str = "c"  # "c" catenary side, "r" rail side (for the split of the losses)


FREE, CAPPED, OFF = 0, 1, 2  # regenerating train modes: I = P/V, V = Umax, I = 0


@dataclass(frozen=True, slots=True)
class SpiceState:
    """The active set: each source's piece (sources.S_*), each train's mode.

    A source is on one piece of its characteristic (Thevenin branch, open, at a current or
    power limit: see sources.py). A regenerating train is
    FREE (full power, V <= Umax), CAPPED (curtailed, V = Umax) or OFF (all its power
    curtailed, V >= Umax): the box complementarity of curtailment.
    """

    source_mode: tuple[int, ...]
    train_mode: tuple[int, ...]


@dataclass(frozen=True, slots=True)
class SpiceNetlist:
    """A snapshot compiled for ngspice; ``render(state)`` gives the netlist text."""

    title: str
    resistors: tuple[Resistor, ...]
    sources: tuple[Source, ...]
    trains: tuple[Train, ...]
    catenary_nodes: frozenset[str]
    nominal_voltage_v: float

    @property
    def floor_v(self) -> float:
        return FLOOR_FRACTION * self.nominal_voltage_v

    def initial_state(self) -> SpiceState:
        idle_or_on = tuple(S_OFF if s.converter else S_ON for s in self.sources)
        return SpiceState(idle_or_on, (FREE,) * len(self.trains))

    @property
    def text(self) -> str:
        """The netlist of the initial active set (rectifiers on, converters idle, trains free)."""
        return self.render(self.initial_state())

    def render(
        self,
        state: SpiceState | None,
        *,
        options: str = NGSPICE_OPTIONS[0],
        guess: dict[str, float] | None = None,
        power_scale: float = 1.0,
        rawfile: str = "result.raw",
    ) -> str:
        """Netlist text for one active set, or with ``state=None`` the behavioural predictor.

        The predictor has every law in one circuit (each source's whole clipped
        characteristic as one B-source, regen caps as a conductance KNEE_S above Umax): its
        answer is only used to guess the active set, which the exact circuits then confirm
        or correct.
        """
        lines = [f"* {self.title}", f".options {options}"]
        lines += [f"R{k} {r.a} {r.b} {r.ohm:.17g}" for k, r in enumerate(self.resistors)]
        nodeset = {n: self.nominal_voltage_v for n in self.catenary_nodes}
        for k, s in enumerate(self.sources):
            lines.append(f"* {s.kind} {s.id}")
            mode = None if state is None else state.source_mode[k]
            if mode is None and s.plain:
                mode = S_ON  # the predictor needs no law for a plain Thevenin branch
            lines += source_lines(k, s, mode, self.floor_v)
            if mode in (S_ON, S_DIS) and s.resistance_ohm > 0:
                nodeset[f"s{k}"] = s.emf_v if mode == S_ON else s.discharge_below_v
        for k, t in enumerate(self.trains):
            if not t.fed:
                lines.append(f"* train {t.id}: unfed (its section has no source)")
                continue
            mode = FREE if state is None else state.train_mode[k]
            lines += [
                f"* train {t.id}",
                f"VM{k} {t.cat} t{k} DC 0",
                self._train_line(k, t, mode, state is None, power_scale),
            ]
            nodeset[f"t{k}"] = self.nominal_voltage_v
        for n, start in nodeset.items():  # warm start from the previous operating point
            nodeset[n] = (guess or {}).get(f"v({n})", start)
        lines.append(".nodeset " + " ".join(f"V({n})={v:.17g}" for n, v in sorted(nodeset.items())))
        lines += [".control", "set filetype=ascii", "op", f"write {rawfile}", "quit 0"]
        lines += [".endc", ".end", ""]
        return "\n".join(lines)

    def _train_line(self, k: int, t: Train, mode: int, predictor: bool, scale: float) -> str:
        if mode == CAPPED:
            return f"VC{k} t{k} {t.rail} DC {t.max_voltage_v:.17g}"
        if mode == OFF:
            return f"IT{k} t{k} {t.rail} DC 0"
        v = _vdiff(f"t{k}", t.rail)
        law = f"{scale * t.power_w:.17g} / max({v}, {self.floor_v})"
        if t.power_w > 0 and t.limit_v:  # f0 + sum of clamped ramps, one per segment
            terms = [f"{t.limit_f[0]:.17g}"]
            for j in range(len(t.limit_v) - 1):
                (ua, ub), (fa, fb) = t.limit_v[j : j + 2], t.limit_f[j : j + 2]
                terms.append(f"{fb - fa:.17g} * min(1, max(0, ({v} - {ua:.17g}) / {ub - ua:.17g}))")
            law += f" * ({' + '.join(terms)})"
        if predictor and t.power_w < 0:
            law = f"min(0, {law} + {KNEE_S} * max(0, {v} - {t.max_voltage_v:.17g}))"
        return f"BT{k} t{k} {t.rail} I = {law}"


def _vdiff(a: str, b: str) -> str:
    return f"V({a})" if b == "0" else f"V({a},{b})"


class Nodes:
    """Union-find over node keys: zero-resistance connections share one SPICE node."""

    def __init__(self) -> None:
        self.parent: dict[tuple[Any, ...], tuple[Any, ...]] = {}

    def find(self, key: tuple[Any, ...]) -> tuple[Any, ...]:
        self.parent.setdefault(key, key)
        while self.parent[key] != key:
            self.parent[key] = self.parent[self.parent[key]]
            key = self.parent[key]
        return key

    def union(self, a: tuple[Any, ...], b: tuple[Any, ...]) -> None:
        self.parent[self.find(a)] = self.find(b)
