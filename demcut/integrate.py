"""Leapfrog (velocity Verlet with half-step velocities) for spheres, with Cundall local damping.

    a_n = (f_n + f_damp) / m;  v_{n+1/2} = v_{n-1/2} + dt a_n;  x_{n+1} = x_n + dt v_{n+1/2}
Rotations alike with I = 0.4 m r^2 (no gyroscopic term for spheres). Local damping per component:
f_damp = -alpha |f| sign(v), with v estimated at time n as v_{n-1/2} + dt/2 a (as YADE does).
Prescribed particles (fixmode 1: all translations and rotations; 2: z translation only) take their
velocity from vpresc; the work their holder does is counted as external work. Loaded particles
(fixmode 3: free, with the external force vpresc added, e.g. a confining pressure) count the work of
that force as external work too.
"""
import numpy as np
from numba import njit, prange

from .twins import serial_and_parallel


@njit(cache=True, inline="always", error_model="numpy")
def _damped(f, v, m, inv_m, alpha, dt):
    """New velocity under force f with local damping; returns (v_new, damping work, kinetic)."""
    vt = v + 0.5 * dt * f * inv_m
    # sign(vt) without a branch: the sign is unpredictable, and as a branch it cost a third of this loop
    sg = (vt > 0.0) - (vt < 0.0)
    vn = v + dt * (f - alpha * abs(f) * sg) * inv_m
    return vn, alpha * abs(f) * sg * 0.5 * (v + vn) * dt, 0.5 * m * v * vn


def integrate(pos, vel, angvel, mass, inertia, fixmode, vpresc, fbuf, force_out, alpha, dt, pos_build):
    """One step for all particles, with the forces summed over the chunk buffers fbuf[t] (which are
    zeroed again for the next step). Returns (kinetic energy, damping dissipation this step, work of
    the holders of prescribed particles this step, max squared displacement since the last neighbour
    build)."""
    n = len(mass)
    nbuf = fbuf.shape[0]
    ke = 0.0
    damp = 0.0
    presc = 0.0
    maxd2 = 0.0
    for p in prange(n):
        f0 = 0.0; f1 = 0.0; f2 = 0.0
        t0 = 0.0; t1 = 0.0; t2 = 0.0
        for b in range(nbuf):
            f0 += fbuf[b, p, 0]; f1 += fbuf[b, p, 1]; f2 += fbuf[b, p, 2]
            t0 += fbuf[b, p, 3]; t1 += fbuf[b, p, 4]; t2 += fbuf[b, p, 5]
            for c in range(6):
                fbuf[b, p, c] = 0.0
        force_out[p, 0] = f0; force_out[p, 1] = f1; force_out[p, 2] = f2
        fm = fixmode[p]
        m = mass[p]
        I = inertia[p]
        im = 1.0 / m
        iI = 1.0 / I
        if fm == 1:
            presc += -(f0 * vpresc[p, 0] + f1 * vpresc[p, 1] + f2 * vpresc[p, 2]) * dt
            for c in range(3):
                vel[p, c] = vpresc[p, c]
                angvel[p, c] = 0.0
        else:
            if fm == 3:
                f0 += vpresc[p, 0]; f1 += vpresc[p, 1]; f2 += vpresc[p, 2]
                force_out[p, 0] = f0; force_out[p, 1] = f1; force_out[p, 2] = f2
            if fm == 2:
                presc += -f2 * vpresc[p, 2] * dt
                vel[p, 2] = vpresc[p, 2]
            else:
                vel[p, 2], dd, kk = _damped(f2, vel[p, 2], m, im, alpha, dt)
                damp += dd; ke += kk
            vel[p, 0], dd, kk = _damped(f0, vel[p, 0], m, im, alpha, dt)
            damp += dd; ke += kk
            vel[p, 1], dd, kk = _damped(f1, vel[p, 1], m, im, alpha, dt)
            damp += dd; ke += kk
            angvel[p, 0], dd, kk = _damped(t0, angvel[p, 0], I, iI, alpha, dt)
            damp += dd; ke += kk
            angvel[p, 1], dd, kk = _damped(t1, angvel[p, 1], I, iI, alpha, dt)
            damp += dd; ke += kk
            angvel[p, 2], dd, kk = _damped(t2, angvel[p, 2], I, iI, alpha, dt)
            damp += dd; ke += kk
            if fm == 3:
                presc += (vpresc[p, 0] * vel[p, 0] + vpresc[p, 1] * vel[p, 1] + vpresc[p, 2] * vel[p, 2]) * dt
        d2 = 0.0
        for c in range(3):
            pos[p, c] += dt * vel[p, c]
            dd = pos[p, c] - pos_build[p, c]
            d2 += dd * dd
        maxd2 = max(maxd2, d2)
    return ke, damp, presc, maxd2


# one source, two compilations: serial (best on a loaded machine) and threaded (see twins.py)
integrate_serial, integrate_parallel = serial_and_parallel(integrate, error_model="numpy")
