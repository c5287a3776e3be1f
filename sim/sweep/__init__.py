"""Parameter sweeps: the spec (``sim.sweep.spec``), a cell's evaluation (``sim.sweep.cell``),
the engine that runs cells on Dask or in this process (``sim.sweep.engine``), its clusters
(``sim.sweep.cluster``) and the tidy table (``sim.sweep.table``)."""
