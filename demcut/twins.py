"""One kernel source compiled twice: serial (best on a loaded machine, or for small systems) and threaded.

numba's on-disk cache names its entries by the function's qualified name and source line, not by the
compile flags. Two dispatchers made from the same function object (one with parallel=True) therefore
share one cache entry, and whichever compiled first is what both load: the threaded kernels ran
serially (2 threads gave the same particle-steps per second as 1). The threaded twin is compiled from a
copy of the function with its own name.
"""
import types

from numba import njit


def serial_and_parallel(fn, **flags):
    """(serial dispatcher, parallel dispatcher) of fn, with separate cache entries."""
    twin = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + "_parallel", fn.__defaults__,
                              fn.__closure__)
    twin.__qualname__ = fn.__qualname__ + "_parallel"
    twin.__doc__ = fn.__doc__
    return njit(cache=True, **flags)(fn), njit(cache=True, parallel=True, **flags)(twin)
