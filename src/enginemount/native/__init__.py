"""The compiled layer, the lowest of the house: the build cache (``build``: C sources
compiled once per machine, CasADi Functions' C twins), the Gauss-Legendre step and screening
kernels (``floquet_kernels``) and the coefficient-row sampler (``rows``). It imports no
other part of enginemount; everything here returns None without a C compiler, and its
callers keep their numpy or CasADi paths."""
