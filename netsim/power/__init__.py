"""Power: the DC traction power network, its nodal solver and the energy ledger."""
