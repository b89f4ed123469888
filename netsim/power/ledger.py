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

import numpy as np

from netsim.power.accounts import SubstationAccounts, TrainAccounts, section_shares
from netsim.power.result import PowerResult
from netsim.power.storage import StorageStep
from netsim.power.tables import FloatArray, IntArray
from netsim.power.topology import CompiledNetwork

__all__ = ["EnergyLedger"]

KWH = 3.6e6


@dataclass
class EnergyLedger:
    """Accumulated energies in joules (totals; per-source arrays where useful)."""

    source_component: IntArray
    n_substations: int
    n_components: int
    substation_delivered_j: FloatArray
    substation_returned_j: FloatArray
    storage_discharged_j: FloatArray
    storage_charged_j: FloatArray
    storage_losses_j: FloatArray
    storage_stored_change_j: FloatArray
    traction_j: float = 0.0
    regen_total_j: float = 0.0  # at the pantographs: line + burned + on board
    regen_onboard_j: float = 0.0
    regen_burned_j: float = 0.0
    regen_line_j: float = 0.0
    regen_to_trains_j: float = 0.0
    regen_to_storage_j: float = 0.0
    regen_to_grid_j: float = 0.0
    regen_to_losses_j: float = 0.0
    losses_catenary_j: float = 0.0
    losses_rail_j: float = 0.0
    unserved_traction_j: float = 0.0  # requested but not delivered (limitation, unfed, collapse)
    duration_s: float = 0.0
    steps: int = 0
    trains: TrainAccounts = field(default_factory=lambda: TrainAccounts.zeros(0))
    substations: SubstationAccounts = field(default_factory=lambda: SubstationAccounts.zeros(0))

    @classmethod
    def for_network(cls, net: CompiledNetwork, *, n_trains: int = 0) -> EnergyLedger:
        """An empty ledger; ``n_trains`` > 0 keeps per-train accounts (fleet indices)."""
        ns, nt = net.n_substations, net.n_sources - net.n_substations
        z = np.zeros
        return cls(
            net.node_component[net.src_p],
            ns,
            net.n_components,
            z(ns),
            z(ns),
            z(nt),
            z(nt),
            z(nt),
            z(nt),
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
        index of every train row of ``res`` (default: row k is train k)."""
        ns = self.n_substations
        p_src = res.source_power_w
        self.substation_delivered_j += np.maximum(p_src[:ns], 0.0) * dt_s
        self.substation_returned_j += np.maximum(-p_src[:ns], 0.0) * dt_s
        self.storage_discharged_j += np.maximum(p_src[ns:], 0.0) * dt_s
        self.storage_charged_j += np.maximum(-p_src[ns:], 0.0) * dt_s
        if storage is not None:
            self.storage_losses_j += storage.losses_j
            self.storage_stored_change_j += storage.stored_change_j
        p = res.train_power_w
        traction = np.maximum(p, 0.0)
        accepted = np.maximum(-p, 0.0)
        self.traction_j += float(traction.sum()) * dt_s
        self.regen_line_j += float(accepted.sum()) * dt_s
        self.regen_burned_j += float(res.train_curtailed_w.sum()) * dt_s
        self.regen_onboard_j += float(res.train_onboard_w.sum()) * dt_s
        self.regen_total_j += (
            float(accepted.sum() + res.train_curtailed_w.sum() + res.train_onboard_w.sum()) * dt_s
        )
        asked = np.maximum(res.train_requested_w, 0.0)
        self.unserved_traction_j += float(np.maximum(asked - traction, 0.0).sum()) * dt_s
        self.losses_catenary_j += res.losses_catenary_w * dt_s
        self.losses_rail_j += res.losses_rail_w * dt_s
        shares = self._attribute(res, traction, accepted, dt_s)
        self.substations.add(res.source_current_a[:ns], p_src[:ns], dt_s)
        if self.trains.min_voltage_v.size:
            idx = np.arange(p.size) if train_index is None else np.asarray(train_index, np.int64)
            if idx.size != p.size or (
                idx.size and not 0 <= idx.min() <= idx.max() < self.trains.min_voltage_v.size
            ):
                raise ValueError(
                    f"train_index must give a fleet index below {self.trains.min_voltage_v.size}"
                    f" for each of the {p.size} trains"
                )
            self.trains.add(
                idx,
                traction=traction,
                requested=res.train_requested_w,
                accepted=accepted,
                burned=res.train_curtailed_w,
                onboard=res.train_onboard_w,
                unserved=np.maximum(asked - traction, 0.0),
                voltage_v=res.train_voltage_v,
                fed=res.train_component >= 0,
                shares=shares,
                dt_s=dt_s,
            )
        self.duration_s += dt_s
        self.steps += 1

    def _attribute(
        self, res: PowerResult, traction: FloatArray, accepted: FloatArray, dt_s: float
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """Section totals of the attribution rule; returns the per-row shares (W)."""
        nc = self.n_components
        comp = np.where(res.train_component >= 0, res.train_component, nc)
        t_c = np.bincount(comp, traction, nc + 1)[:nc]
        r_c = np.bincount(comp, accepted, nc + 1)[:nc]
        ns = self.n_substations
        p_src = res.source_power_w
        s_c = np.bincount(self.source_component[ns:], np.maximum(-p_src[ns:], 0.0), nc)
        g_c = np.bincount(self.source_component[:ns], np.maximum(-p_src[:ns], 0.0), nc)
        to_trains = np.minimum(r_c, t_c)
        rest = r_c - to_trains
        to_storage = np.minimum(rest, s_c)
        rest -= to_storage
        to_grid = np.minimum(rest, g_c)
        self.regen_to_trains_j += float(to_trains.sum()) * dt_s
        self.regen_to_storage_j += float(to_storage.sum()) * dt_s
        self.regen_to_grid_j += float(to_grid.sum()) * dt_s
        self.regen_to_losses_j += float((rest - to_grid).sum()) * dt_s
        return (
            section_shares(comp, accepted, to_trains, r_c),
            section_shares(comp, accepted, to_storage, r_c),
            section_shares(comp, accepted, to_grid, r_c),
            section_shares(comp, accepted, rest - to_grid, r_c),
            section_shares(comp, traction, to_trains, t_c),
        )

    @property
    def losses_j(self) -> float:
        return self.losses_catenary_j + self.losses_rail_j

    def inputs_j(self) -> float:
        return (
            float(self.substation_delivered_j.sum() + self.storage_discharged_j.sum())
            + self.regen_line_j
        )

    def outputs_j(self) -> float:
        return (
            self.traction_j
            + float(self.substation_returned_j.sum() + self.storage_charged_j.sum())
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
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name.endswith("_j"):
                out[f.name[:-2] + "_kwh"] = float(np.sum(value)) / KWH
        out["losses_kwh"] = self.losses_j / KWH
        out["closure_error_kwh"] = self.closure_error_j() / KWH
        return out
