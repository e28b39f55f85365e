"""Execution: where many Floquet points are computed. Executors (in this process, local
worker processes, a process pool or Dask), the lanes that keep them busy, the chunks a
run is cut into, the checkpoints that make it resumable, the worker registry of models,
and the run context that carries these options from the caller down (one object, no
module globals). Below the analysis kinds and the design; above the Floquet engine."""
