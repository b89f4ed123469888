"""Service: live publishing (Zenoh), recordings (Rerun) and batch runs (Dask)."""
