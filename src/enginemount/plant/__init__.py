"""The physical plant: the engine's bodies and loads (``engine``), mount elements and
their registry (``mounts``), the flattening of a plant into named parameters
(``parameters``) and the physical checks (``checks``)."""
