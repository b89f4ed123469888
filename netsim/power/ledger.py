"""Energy ledger over a run of steps: where every joule came from and went.

``EnergyLedger.add(result, dt_s, storage_step)`` integrates one solve over its
step (rectangle rule: the step's powers are held for ``dt_s``).

Attribution of regenerated energy (per step, per electrically isolated section):
the regeneration accepted by the line ``R`` first supplies the traction ``T`` of
the trains of the same section (``min(R, T)``), what is left charges the
section's storage (``min(., storage charging)``), then is returned to the grid
through reversible substations (``min(., returned)``), and any remainder covers
line losses. Regeneration
burned on board (voltage limit) and absorbed by on-board storage are counted
separately before the line. Per train (``EnergyLedger.trains``, by fleet index) each
section's shares are split pro rata: among its regenerating trains by what each put into
the line, the part used by traction among its consuming trains by their traction
(:mod:`netsim.power.accounts`, which also keeps substation peak and RMS currents and the
trains' lowest and mean useful voltages).

Closure: ``substations delivered + storage discharged + regeneration accepted
= traction + substations returned + storage charged + line losses``; the ledger
reports the difference, relative to the throughput.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from functools import cache
from typing import Any

import numpy as np

from netsim.power.accounts import SubstationAccounts, TrainAccounts
from netsim.power.ledger_kernel import N_TOTALS, SUMS, ledger_step
from netsim.power.result import PowerResult
from netsim.power.storage import StorageStep
from netsim.power.tables import FloatArray, IntArray
from netsim.power.topology import CompiledNetwork

__all__ = ["EnergyLedger"]

KWH = 3.6e6
#: the line's totals in the order the summary reports them
_TOTALS_ORDER = (
    "traction_j", "regen_total_j", "regen_onboard_j", "regen_burned_j", "regen_line_j",
    "regen_to_trains_j", "regen_to_storage_j", "regen_to_grid_j", "regen_to_losses_j",
    "losses_catenary_j", "losses_rail_j", "unserved_traction_j",
)  # fmt: skip
if sorted(_TOTALS_ORDER) != sorted(SUMS):
    raise ImportError("power.ledger: the summary's totals are not ledger_kernel.SUMS")


class _Total:
    """A running total of the line (J): its entry of the ledger's ``_sums``."""

    __slots__ = ("row",)

    def __init__(self, name: str) -> None:
        self.row = SUMS.index(name)

    def __get__(self, obj: Any, owner: Any = None) -> float:
        return float(obj._sums[self.row])


@dataclass
class EnergyLedger:
    """Accumulated energies in joules (totals; per-source arrays where useful)."""

    source_component: IntArray
    n_substations: int
    n_components: int
    _sources: FloatArray  # (2, n_sources): delivered / discharged, returned / charged
    storage_losses_j: FloatArray
    storage_stored_change_j: FloatArray
    duration_s: float = 0.0
    steps: int = 0
    trains: TrainAccounts = field(default_factory=lambda: TrainAccounts.zeros(0))
    substations: SubstationAccounts = field(default_factory=lambda: SubstationAccounts.zeros(0))
    _totals: FloatArray = field(default_factory=lambda: np.zeros(N_TOTALS), repr=False)
    #: the line's running totals (``ledger_kernel.SUMS``; read as the ``*_j`` below)
    _sums: FloatArray = field(default_factory=lambda: np.zeros(len(SUMS)), repr=False)
    _no_index: IntArray = field(default_factory=lambda: np.zeros(0, np.int64), repr=False)
    #: the last ``train_index`` checked (the engine passes the same array while the same
    #: trains run: it is checked once, not every step)
    _checked_index: IntArray | None = field(default=None, repr=False)
    #: accounts of sources out of the network now, by id (``source_accounts`` rows)
    away_substations: dict[str, FloatArray] = field(default_factory=dict)
    away_storage: dict[str, FloatArray] = field(default_factory=dict)

    # the line's running totals, J (the ledger's kernel adds each step's to ``_sums``)
    traction_j = _Total("traction_j")
    regen_total_j = _Total("regen_total_j")  # at the pantographs: line + burned + on board
    regen_onboard_j = _Total("regen_onboard_j")
    regen_burned_j = _Total("regen_burned_j")
    regen_line_j = _Total("regen_line_j")
    regen_to_trains_j = _Total("regen_to_trains_j")
    regen_to_storage_j = _Total("regen_to_storage_j")
    regen_to_grid_j = _Total("regen_to_grid_j")
    regen_to_losses_j = _Total("regen_to_losses_j")
    losses_catenary_j = _Total("losses_catenary_j")
    losses_rail_j = _Total("losses_rail_j")
    # requested but not delivered (limitation, unfed, collapse)
    unserved_traction_j = _Total("unserved_traction_j")

    @classmethod
    def for_network(cls, net: CompiledNetwork, *, n_trains: int = 0) -> EnergyLedger:
        """An empty ledger; ``n_trains`` > 0 keeps per-train accounts (fleet indices)."""
        ns, nt = net.n_substations, net.n_sources - net.n_substations
        return cls(
            net.node_component[net.src_p].astype(np.int64),
            ns,
            net.n_components,
            np.zeros((2, ns + nt)),
            np.zeros(nt),
            np.zeros(nt),
            trains=TrainAccounts.zeros(n_trains),
            substations=SubstationAccounts.zeros(ns),
        )

    def add(
        self,
        res: PowerResult,
        dt_s: float,
        storage: StorageStep | None = None,
        *,
        train_index: IntArray | None = None,
    ) -> None:
        """Accumulate one solve held over ``dt_s`` seconds; ``train_index`` gives the fleet
        index of every train row of ``res`` (distinct; default: row k is train k)."""
        ledger_step(
            res.train_power_w,
            res.train_requested_w,
            res.train_curtailed_w,
            res.train_onboard_w,
            res.train_voltage_v,
            res.train_component,
            res.source_power_w,
            res.source_current_a,
            res.losses_catenary_w,
            res.losses_rail_w,
            *self.step_arrays(res.train_power_w.size, dt_s, train_index),
        )
        self.added(dt_s, storage)

    def step_arrays(self, n: int, dt_s: float, train_index: IntArray | None) -> tuple[Any, ...]:
        """``ledger_step``'s arguments after the solve's ten (the ledger's own arrays) for
        a solve of ``n`` trains held ``dt_s``, ``train_index`` as :meth:`add` takes it
        (checked)."""
        accounts = self.trains.values
        if accounts.shape[1]:
            idx = np.arange(n) if train_index is None else np.asarray(train_index, np.int64)
            if idx is not self._checked_index or idx.size != n:
                if idx.size != n or (
                    idx.size and not 0 <= idx.min() <= idx.max() < accounts.shape[1]
                ):
                    raise ValueError(
                        f"train_index must give a fleet index below {accounts.shape[1]}"
                        f" for each of the {n} trains"
                    )
                self._checked_index = idx if train_index is not None else None
        else:
            idx = self._no_index
        return (self.source_component, self.n_substations, self.n_components, float(dt_s), idx,
                accounts, self._totals, self._sums, self._sources,
                self.substations.values)  # fmt: skip

    def added(self, dt_s: float, storage: StorageStep | None) -> None:
        """The rest of :meth:`add` after ``ledger_step`` ran with :meth:`step_arrays` (the
        storage's step, the time)."""
        if storage is not None and storage.losses_j.size:
            self.storage_losses_j += storage.losses_j
            self.storage_stored_change_j += storage.stored_change_j
        self.substations.duration_s += dt_s
        self.duration_s += dt_s
        self.steps += 1

    # ---- carrying the accounts over a recompile (live control) ----------------------
    def source_accounts(
        self, substation_ids: tuple[str, ...], storage_ids: tuple[str, ...]
    ) -> dict[str, FloatArray]:
        """Every per-source account by element id (``ids`` in the order of this ledger's
        network): a substation's row is (delivered, returned, then the four rows of
        ``SubstationAccounts.values``), a storage unit's (discharged, charged, losses,
        stored change)."""
        ns, src = self.n_substations, self._sources
        # two new blocks, one column per source (the live service asks every step)
        subs = np.concatenate((src[:, :ns], self.substations.values)).T.copy()
        store = np.stack(
            (src[0, ns:], src[1, ns:], self.storage_losses_j, self.storage_stored_change_j), axis=1
        )
        # (ids may be the first of this network's sources only: ``carried_to`` asks so)
        out: dict[str, FloatArray] = dict(zip(substation_ids, subs, strict=False))
        out.update(zip(storage_ids, store, strict=False))
        return out

    def carried_to(
        self,
        net: CompiledNetwork,
        ids: tuple[tuple[str, ...], tuple[str, ...]],
        new_ids: tuple[tuple[str, ...], tuple[str, ...]],
    ) -> EnergyLedger:
        """A ledger for the recompiled ``net`` that continues this one: the line's totals
        and the trains' accounts as they are, each source's accounts by its id — never by
        array position, the sources' order changes when one leaves the network. ``ids``:
        (substation, storage) ids of this ledger's network, ``new_ids``: of ``net``. A
        source that left keeps its accounts in ``away`` (they stay in the totals and the
        closure) until it comes back; a new one starts at zero."""
        new = EnergyLedger.for_network(net, n_trains=0)
        new._sums[:] = self._sums
        new.duration_s, new.steps, new.trains = self.duration_s, self.steps, self.trains
        new.substations.duration_s = self.substations.duration_s
        subs = {**self.away_substations, **self.source_accounts(ids[0], ())}
        sto = {**self.away_storage, **self.source_accounts((), ids[1])}
        ns = new.n_substations
        for i, sid in enumerate(new_ids[0]):
            if sid in subs:
                row = subs.pop(sid)
                new._sources[:, i] = row[:2]
                new.substations.values[:, i] = row[2:]
        for j, sid in enumerate(new_ids[1]):
            if sid in sto:
                row = sto.pop(sid)
                new._sources[:, ns + j] = row[:2]
                new.storage_losses_j[j], new.storage_stored_change_j[j] = row[2], row[3]
        new.away_substations, new.away_storage = subs, sto
        return new

    def _away(self, storage: bool, row: int) -> float:
        away = self.away_storage if storage else self.away_substations
        return float(sum(a[row] for a in away.values()))

    @property
    def substation_delivered_j(self) -> FloatArray:
        out: FloatArray = self._sources[0, : self.n_substations]
        return out

    @property
    def substation_returned_j(self) -> FloatArray:
        out: FloatArray = self._sources[1, : self.n_substations]
        return out

    @property
    def storage_discharged_j(self) -> FloatArray:
        out: FloatArray = self._sources[0, self.n_substations :]
        return out

    @property
    def storage_charged_j(self) -> FloatArray:
        out: FloatArray = self._sources[1, self.n_substations :]
        return out

    @property
    def losses_j(self) -> float:
        return self.losses_catenary_j + self.losses_rail_j

    def inputs_j(self) -> float:
        return (
            float(self.substation_delivered_j.sum() + self.storage_discharged_j.sum())
            + self._away(False, 0)
            + self._away(True, 0)
            + self.regen_line_j
        )

    def outputs_j(self) -> float:
        return (
            self.traction_j
            + float(self.substation_returned_j.sum() + self.storage_charged_j.sum())
            + self._away(False, 1)
            + self._away(True, 1)
            + self.losses_j
        )

    def closure_error_j(self) -> float:
        """Inputs minus outputs of the line (0 up to rounding)."""
        return self.inputs_j() - self.outputs_j()

    def closure_relative(self) -> float:
        throughput = self.inputs_j() + self.outputs_j()
        return abs(self.closure_error_j()) / throughput if throughput > 0 else 0.0

    def summary_kwh(self) -> dict[str, float]:
        """Every total in kWh (per-source arrays summed), plus the closure."""
        out: dict[str, float] = {}
        names = _summary_names()
        away = {
            "substation_delivered_j": self._away(False, 0),
            "substation_returned_j": self._away(False, 1),
            "storage_discharged_j": self._away(True, 0),
            "storage_charged_j": self._away(True, 1),
            "storage_losses_j": self._away(True, 2),
            "storage_stored_change_j": self._away(True, 3),
        }
        for name in names:
            value = getattr(self, name)
            total = (value if type(value) is float else float(np.sum(value))) + away.get(name, 0.0)
            out[name[:-2] + "_kwh"] = total / KWH
        out["losses_kwh"] = self.losses_j / KWH
        out["closure_error_kwh"] = self.closure_error_j() / KWH
        return out


@cache
def _summary_names() -> tuple[str, ...]:
    """The totals ``summary_kwh`` reports: the storage's per-unit fields, the line's totals
    (``SUMS``, in the order of ``_TOTALS_ORDER``), the per-source sums."""
    own = tuple(f.name for f in fields(EnergyLedger) if f.name.endswith("_j"))
    extra = ("substation_delivered_j", "substation_returned_j")
    return (*own, *_TOTALS_ORDER, *extra, "storage_discharged_j", "storage_charged_j")
