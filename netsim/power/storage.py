"""Stationary storage: open-circuit voltage from SOC, SOC integration, losses.

Passive storage (seed 000, Fig. 4): an ideal source ``E(SOC)`` behind a series
resistance ``Rs``, with a self-discharge resistance ``Rp`` across the ideal
source. Its terminal law is the Thevenin ``u = E + Rs*i`` (``i`` charging).
Converter-controlled storage: the line sees the converter's control law (see
:mod:`netsim.power.laws`); the battery behind it exchanges the terminal power
through the converter efficiency.

SOC (seed 000, eq. 9): ``dSOC/dt = eta_in * P_in / E_max`` when charging and
``-P_out / (eta * E_max)`` when discharging, ``P`` being the power of the
ideal source (passive) or at the terminal (converter); self-discharge
``E^2/Rp`` is drawn from the ideal source.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from netsim.power.laws import S_BASE, S_REG_OUT, SourceParams
from netsim.power.tables import OCV_SQRT, OCV_TABLE, FeedTable, FloatArray, StorageTable

__all__ = ["StorageState", "StorageStep"]


@dataclass(frozen=True)
class StorageStep:
    """Energy flows of each storage over one step (joules; > 0 as named)."""

    terminal_in_j: FloatArray  # energy charged from the line (terminal, >= 0)
    terminal_out_j: FloatArray  # energy discharged into the line (terminal, >= 0)
    stored_change_j: FloatArray  # change of the stored energy
    losses_j: FloatArray  # series resistance, self-discharge and conversion losses


_NONE = np.zeros(0)
_NO_STORAGE = StorageStep(_NONE, _NONE, _NONE, _NONE)


class StorageState:
    """State of charge of every storage; builds the sources' parameters for a solve."""

    def __init__(self, table: StorageTable) -> None:
        self.table = table
        self.soc = table.initial_soc.copy()
        # the sources' parameters and the open-circuit voltages at the SOC they were built
        # at; ``_moved``: the SOC has changed since (``advance``)
        self._sp: SourceParams | None = None
        self._sub: FeedTable | None = None
        self._ocv: FloatArray | None = None
        self._moved = False
        self._table_k = [int(k) for k in np.flatnonzero(table.ocv_kind == OCV_TABLE)]
        self._sqrt = np.flatnonzero(table.ocv_kind == OCV_SQRT)

    def ocv(self) -> FloatArray:
        """The open-circuit voltage of every storage unit at its SOC now (do not modify)."""
        if self._ocv is None:
            t, soc = self.table, self.soc
            e = t.open_circuit_voltage_v.copy()
            for k in self._table_k:
                e[k] = float(np.interp(soc[k], t.ocv_soc[k], t.ocv_voltage_v[k]))
            sq = self._sqrt
            if sq.size:
                e[sq] = t.open_circuit_voltage_v[sq] * np.sqrt(np.clip(soc[sq], 0.0, None))
            self._ocv = e
        return self._ocv

    def source_params(self, sub: FeedTable) -> SourceParams:
        """The sources' parameters at the storage units' SOC now. After a step only the
        storage's voltages (a passive unit's OCV) and its permission to charge or discharge
        (its SOC limits) can have changed: the same object while neither did, else one that
        shares every other array (``SourceParams.with_e_v``), so that what is cached on it
        (the compiled rules' arrays, the steady formulation) stays valid as long as it can."""
        sp = self._sp
        if sp is None or sub is not self._sub:
            sp = self._build(sub)
        elif self._moved:
            sp = self._after_step(sp, sub)
        self._sp, self._sub, self._moved = sp, sub, False
        return sp

    def _after_step(self, sp: SourceParams, sub: FeedTable) -> SourceParams:
        t, ns = self.table, len(sub.ids)
        if (self.soc < t.soc_max).tobytes() != sp.allow_in[ns:].tobytes() or (
            self.soc > t.soc_min
        ).tobytes() != sp.allow_out[ns:].tobytes():
            return self._build(sub)  # a unit reached or left an SOC limit (its modes change)
        e_sto = np.where(t.converter, t.charge_above_v, self.ocv())
        if e_sto.tobytes() == sp.e_v[ns:].tobytes():
            return sp
        e_v = sp.e_v.copy()
        e_v[ns:] = e_sto
        return sp.with_e_v(e_v)

    def _build(self, sub: FeedTable) -> SourceParams:
        t = self.table
        inf = np.full(len(sub.ids), np.inf)
        e_sto = np.where(t.converter, t.charge_above_v, self.ocv())
        # a reversible substation with an inverter threshold is a converter characteristic:
        # rectifying below its no-load voltage, idle up to the threshold, inverting above
        inv = sub.inverter_threshold()
        dead_band = ~np.isnan(inv)
        return SourceParams(
            e_v=np.concatenate((np.where(dead_band, inv, sub.no_load_voltage_v), e_sto)),
            r_ohm=np.concatenate((sub.internal_resistance_ohm, t.series_resistance_ohm)),
            converter=np.concatenate((dead_band, t.converter)),
            v_dis=np.concatenate(
                (np.where(dead_band, sub.no_load_voltage_v, 0.0), t.discharge_below_v)
            ),
            i_out=np.concatenate((sub.max_current_a, t.max_discharge_current_a)),
            i_in=np.concatenate(
                (np.where(sub.reversible, sub.max_return_current_a, 0.0), t.max_charge_current_a)
            ),
            p_out=np.concatenate((inf, t.max_discharge_power_w)),
            p_in=np.concatenate((inf, t.max_charge_power_w)),
            allow_in=np.concatenate((sub.reversible, self.soc < t.soc_max)),
            allow_out=np.concatenate((np.ones(inf.size, bool), self.soc > t.soc_min)),
            start_mode=np.concatenate(
                (np.where(dead_band, S_REG_OUT, S_BASE), np.full(len(t.ids), S_BASE))
            ).astype(np.int64),
        )

    def advance(
        self, voltage_v: FloatArray, current_a: FloatArray, dt_s: float, *, n_substations: int
    ) -> StorageStep:
        """The units' step over ``dt_s`` at the sources' solved voltages and currents
        (``PowerResult.source_voltage_v``, ``source_current_a``: the substations' first)."""
        t = self.table
        if not t.ids:
            return _NO_STORAGE
        u = voltage_v[n_substations:]
        i_in = -current_a[n_substations:]  # charging current
        p_term = u * i_in
        e = self.ocv()
        self_dis = np.where(
            np.isfinite(t.parallel_resistance_ohm), e * e / t.parallel_resistance_ohm, 0.0
        )
        passive = ~t.converter
        # power into the ideal source (passive) or the battery behind the converter
        p_src = np.where(passive, e * i_in, p_term) - self_dis
        eta = t.efficiency
        d_stored = np.where(p_src > 0.0, eta * p_src, p_src / eta) * dt_s
        finite = np.isfinite(t.capacity_j)
        if finite.any():
            self.soc[finite] += d_stored[finite] / t.capacity_j[finite]
            self._ocv, self._moved = None, True
        terminal = p_term * dt_s
        return StorageStep(
            terminal_in_j=np.maximum(terminal, 0.0),
            terminal_out_j=np.maximum(-terminal, 0.0),
            stored_change_j=d_stored,
            losses_j=terminal - d_stored,
        )
