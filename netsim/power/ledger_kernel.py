"""One solve's energy accounts, compiled: the ledger's step (``EnergyLedger.add``).

The stepping loop adds a solve to the ledger every step; done with numpy that is some
sixty small array operations (≈ 0.3–0.6 ms a step). This kernel is the implementation of
the ledger's rules (module docstring of :mod:`netsim.power.ledger`): per isolated section,
accepted regeneration supplies the section's traction first, then its storage charging,
then the grid through reversible substations, and the rest covers line losses; each
section's shares are split among its regenerating trains pro rata to what each put into
the line, the part used by traction among its consuming trains pro rata to their
traction. Tested against closed forms and the ledger's closure in tests/power.
"""

from __future__ import annotations

import numpy as np

from netsim.jit import njit
from netsim.power.tables import FloatArray, IntArray

__all__ = ["N_TOTALS", "N_TRAIN_ROWS", "SUMS", "TOTALS", "TRAIN_ROWS", "ledger_step"]

#: rows of the totals increment the kernel returns (joules over the step)
TOTALS = (
    "traction_j",
    "regen_line_j",
    "regen_burned_j",
    "regen_onboard_j",
    "unserved_traction_j",
    "regen_to_trains_j",
    "regen_to_storage_j",
    "regen_to_grid_j",
    "regen_to_losses_j",
)
N_TOTALS = len(TOTALS)
#: the line's running totals the kernel adds each step's to (joules so far): those of
#: ``TOTALS``, then the regeneration at the pantographs (line + burned + on board) and the
#: catenary's and the rail's losses
SUMS = (*TOTALS, "regen_total_j", "losses_catenary_j", "losses_rail_j")
#: rows of the per-train accounts matrix (``TrainAccounts.values``)
TRAIN_ROWS = (
    "traction_j",
    "regen_line_j",
    "regen_burned_j",
    "regen_onboard_j",
    "regen_to_trains_j",
    "regen_to_storage_j",
    "regen_to_grid_j",
    "regen_to_losses_j",
    "traction_from_regen_j",
    "unserved_traction_j",
    "min_voltage_v",
    "useful_voltage_vs",
    "traction_time_s",
)
N_TRAIN_ROWS = len(TRAIN_ROWS)
_MIN_V = TRAIN_ROWS.index("min_voltage_v")


@njit(cache=True)
def ledger_step(  # noqa: PLR0917 (a kernel takes its arrays positionally)
    p: FloatArray,
    requested: FloatArray,
    curtailed: FloatArray,
    onboard: FloatArray,
    voltage: FloatArray,
    comp: IntArray,
    src_power: FloatArray,
    src_current: FloatArray,
    cat_loss: float,
    rail_loss: float,
    src_comp: IntArray,
    n_sub: int,
    n_comp: int,
    dt: float,
    idx: IntArray,
    trains: FloatArray,
    totals: FloatArray,
    sums: FloatArray,
    sources: FloatArray,
    sub_acc: FloatArray,
) -> None:
    """Accumulate one solve held for ``dt`` seconds (``cat_loss``, ``rail_loss``: its
    catenary's and rail's losses, W).

    ``trains``: (N_TRAIN_ROWS, n_fleet) per-train accounts, rows of ``idx`` updated (no
    repeats), or an empty (N_TRAIN_ROWS, 0) array for none. ``totals``: (N_TOTALS,) set to
    this step's increments; ``sums``: (len(SUMS),) the running totals, accumulated.
    ``sources``: (4, n_sources) delivered, returned (substations) /
    discharged, charged (storage) J, accumulated. ``sub_acc``: (4, n_sub) peak current, peak
    return current, peak power, ∫i² dt, accumulated."""
    n = p.size
    totals[:] = 0.0
    t_c = np.zeros(n_comp + 1)
    r_c = np.zeros(n_comp + 1)
    s_c = np.zeros(n_comp + 1)
    g_c = np.zeros(n_comp + 1)
    for k in range(n):
        c = comp[k] if comp[k] >= 0 else n_comp
        tr = p[k] if p[k] > 0.0 else 0.0
        ac = -p[k] if p[k] < 0.0 else 0.0
        asked = requested[k] if requested[k] > 0.0 else 0.0
        short = asked - tr if asked > tr else 0.0
        t_c[c] += tr
        r_c[c] += ac
        totals[0] += tr * dt
        totals[1] += ac * dt
        totals[2] += curtailed[k] * dt
        totals[3] += onboard[k] * dt
        totals[4] += short * dt
    for j in range(src_power.size):
        pw = src_power[j] * dt
        if pw > 0.0:
            sources[0, j] += pw
        else:
            sources[1, j] -= pw
        c = src_comp[j]
        if src_power[j] < 0.0:
            if j < n_sub:
                g_c[c] -= src_power[j]
            else:
                s_c[c] -= src_power[j]
    for j in range(n_sub):
        i = src_current[j]
        pw = src_power[j]
        sub_acc[0, j] = max(sub_acc[0, j], i)
        sub_acc[1, j] = max(sub_acc[1, j], -i)
        sub_acc[2, j] = max(sub_acc[2, j], pw)
        sub_acc[3, j] += i * i * dt
    # per section: trains first, then storage, then grid, the rest to losses
    to_t = np.zeros(n_comp + 1)
    to_s = np.zeros(n_comp + 1)
    to_g = np.zeros(n_comp + 1)
    to_l = np.zeros(n_comp + 1)
    for c in range(n_comp):
        a = min(r_c[c], t_c[c])
        rest = r_c[c] - a
        b = min(rest, s_c[c])
        rest -= b
        g = min(rest, g_c[c])
        to_t[c], to_s[c], to_g[c], to_l[c] = a, b, g, rest - g
        totals[5] += a * dt
        totals[6] += b * dt
        totals[7] += g * dt
        totals[8] += (rest - g) * dt
    for j in range(N_TOTALS):
        sums[j] += totals[j]
    sums[N_TOTALS] += totals[1] + totals[2] + totals[3]
    sums[N_TOTALS + 1] += cat_loss * dt
    sums[N_TOTALS + 2] += rail_loss * dt
    if trains.shape[1] == 0:
        return
    for k in range(n):
        row = idx[k]
        c = comp[k] if comp[k] >= 0 else n_comp
        tr = p[k] if p[k] > 0.0 else 0.0
        ac = -p[k] if p[k] < 0.0 else 0.0
        asked = requested[k] if requested[k] > 0.0 else 0.0
        trains[0, row] += tr * dt
        trains[1, row] += ac * dt
        trains[2, row] += curtailed[k] * dt
        trains[3, row] += onboard[k] * dt
        if ac > 0.0 and r_c[c] > 0.0:
            share = ac / r_c[c] * dt
            trains[4, row] += share * to_t[c]
            trains[5, row] += share * to_s[c]
            trains[6, row] += share * to_g[c]
            trains[7, row] += share * to_l[c]
        if tr > 0.0 and t_c[c] > 0.0:
            trains[8, row] += tr / t_c[c] * to_t[c] * dt
        trains[9, row] += (asked - tr if asked > tr else 0.0) * dt
        fed = comp[k] >= 0
        if fed and voltage[k] < trains[_MIN_V, row]:
            trains[_MIN_V, row] = voltage[k]
        if fed and asked > 0.0 and tr > 0.0:
            trains[11, row] += voltage[k] * dt
            trains[12, row] += dt
