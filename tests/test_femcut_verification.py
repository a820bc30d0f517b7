"""femcut verification against exact or classical solutions (docs/physics.md, "Exact solutions").

Each test states its tolerance and why. They run in seconds on the small meshes used here.
"""
import math

import numpy as np
import pytest

from femcut import Material, Pick
from femcut.discretise import discretise
from femcut.mesh import box, graded_axis
from femcut.simulation import Simulation
from femcut.virtual_tests import VirtualTestSetup, ucs_test

LAYER_B = dict(density=2750.0, young=3.10e9, poisson=0.22, bts=4.13e6, cohesion=4.70e6, friction_angle_deg=42.52)


@pytest.fixture(scope="module")
def rock():
    return Material.from_lab(**LAYER_B)


def test_p_wave_arrival_in_a_bar(rock):
    """Uniaxial-strain bar (lateral motion suppressed), velocity step at x = 0: the front travels at
    cp = sqrt(E (1-nu) / (rho (1+nu) (1-2nu))). The half-amplitude crossing at x = 60 mm must arrive at
    x / cp within 2 % (central differences with lumped mass disperse the front over a few elements,
    about 1 % of the 60 elements travelled, symmetrically about the exact arrival)."""
    length, h, probe_x, v0 = 0.1, 1e-3, 0.06, 0.01
    d = discretise(box(np.linspace(0, length, 101), np.linspace(0, 2e-3, 3), np.linspace(0, 2e-3, 3)))
    sim = Simulation(d, rock, elastic=True)
    x = d.points
    every = np.arange(d.n_nodes)
    sim.prescribe(every, 1)
    sim.prescribe(every, 2)
    sim.prescribe(np.nonzero(x[:, 0] < 1e-12)[0], 0, v0)
    probe = np.nonzero(np.abs(x[:, 0] - probe_x) < 1e-12)[0]
    expected = probe_x / rock.p_wave_speed
    ts, vs = [0.0], [0.0]
    while sim.acc[0] < 1.3 * expected:
        sim.run_chunk(5, 5)
        ts.append(sim.acc[0])
        vs.append(sim.v[probe, 0].mean())
    ts, vs = np.array(ts), np.array(vs)
    i = int(np.argmax(vs > 0.5 * v0))
    arrival = ts[i - 1] + (0.5 * v0 - vs[i - 1]) / (vs[i] - vs[i - 1]) * (ts[i] - ts[i - 1])
    assert abs(arrival / expected - 1) < 0.02, (arrival, expected)


def test_elastic_ucs_slope_is_young(rock):
    """Frictionless platens on a P1 cylinder: homogeneous uniaxial stress, so the slope is E up to the loading's
    dynamic error. Local damping (0.7) resists the nodes' motion while the specimen is being loaded, so the slope
    is low at the virtual tests' 25 wave transits to the target strain and converges to E as the loading slows
    (measured with the load sampled every step: -1.08 % at 25 transits, -0.42 % at 50, -0.14 % at 100; with
    damping 0.3, -0.26 % at 25). Sampled every 50 steps, the 25-transit slope aliased to -0.74 %."""
    err = [ucs_test(rock, VirtualTestSetup(ucs_element=8e-3, transits=t), elastic=True, max_strain=0.012).young
           / rock.young - 1 for t in (25, 100)]
    assert -0.02 < err[0] < 0, err
    assert abs(err[1]) < 0.003 and abs(err[1]) < abs(err[0]) / 4, err


def test_energy_balance_prescribed_compression(rock):
    """Undamped elastic block squeezed dynamically by a moving face: work of the supports equals
    stored + kinetic energy. Central differences conserve energy to O(dt^2); 2 % is the issue's bar."""
    d = discretise(box(np.linspace(0, 0.02, 11), np.linspace(0, 0.01, 6), np.linspace(0, 0.01, 6)))
    sim = Simulation(d, rock, elastic=True, damping=0.0)
    x = d.points
    sim.prescribe(np.nonzero(x[:, 0] < 1e-12)[0], 0)
    sim.prescribe(np.nonzero(x[:, 0] > 0.02 - 1e-12)[0], 0, -0.5)
    sim.ramp_time = 2e-6
    sim.run_chunk(600, 600)
    e = sim.energies()
    balance = e["stored"] + e["kinetic"]
    assert e["work_supports"] > 0
    assert abs(balance / e["work_supports"] - 1) < 0.02, e


def _quarter_space_indentation(rock, depth, h, tip_radius, friction=0.0, damping=0.7, size=8e-3):
    """Quarter of an elastic half-space (symmetry planes x = 0 and y = 0), pick axis on their line."""
    ax = graded_axis(0, size, 0, 8 * h, h, 1.25, 20 * h)
    d = discretise(box(ax, ax, -ax[::-1]))
    sim = Simulation(d, rock, elastic=True, damping=damping, dt_safety=0.5)  # at 0.7 the exponent is 2.22
    x = d.points
    sim.prescribe(np.nonzero(x[:, 0] < 1e-12)[0], 0)
    sim.prescribe(np.nonzero(x[:, 1] < 1e-12)[0], 1)
    base = np.nonzero(x[:, 2] < -size + 1e-12)[0]
    for i in range(3):
        sim.prescribe(base, i)
    speed = depth / (30 * size / rock.p_wave_speed)  # 30 transits: quasi-static
    pick = Pick(tip_radius=tip_radius, friction=friction)
    sim.set_pick(pick, (0, 0, tip_radius), (0, 0, 1), (0, 0, -speed), penalty_scale=1.0)
    n = int(depth / speed / sim.stable_dt())
    out = []
    for _ in range(40):
        rows = sim.run_chunk(n // 40, n // 40)
        out.append((sim.acc[9], 4 * rows[-1][4]))
    return sim, np.array(out)


def test_sneddon_cone(rock):
    """Rigid cone (half-angle 40 deg) on an elastic half-space: F = (2/pi) E/(1-nu^2) tan(alpha) h^2.

    The tip is blunted (r_t = 0.05 mm, a fifth of an element) so that the penalty penetration stays
    below the tip radius; far from it the pick is a sharp cone with its apex r_t (1/sin(alpha) - 1)
    below the sphere, and that virtual apex depth is the h of Sneddon's formula.
    Exponent of F(h) between h and h/2: 2 within 0.15 (the first elements in contact make F(h) step-wise).
    Prefactor: FE / Sneddon in [0.85, 1.30]. Sneddon ignores the inward radial displacement of the
    surface, which makes it underestimate the force of a sharp cone (Hay et al. 1999: of order 10-30 % at
    40 deg), while the penalty compliance and a contact radius of only about 4 elements make the FE
    model softer by up to about 15 %.
    """
    tip = 0.05e-3
    sim, out = _quarter_space_indentation(rock, 1.2e-3, 0.25e-3, tip)
    alpha = math.radians(40.0)
    h_eff = out[:, 0] + tip * (1 / math.sin(alpha) - 1)
    sneddon = 2 / math.pi * rock.young / (1 - rock.poisson ** 2) * math.tan(alpha) * h_eff ** 2
    ratio_end = np.mean(out[-4:, 1] / sneddon[-4:])  # mean over the last 0.1 mm (sample noise)
    f1, f2 = np.mean(out[17:22, 1]), np.mean(out[-5:, 1])
    exponent = math.log(f2 / f1) / math.log(np.mean(h_eff[-5:]) / np.mean(h_eff[17:22]))
    assert abs(exponent - 2) < 0.15, exponent
    assert 0.85 < ratio_end < 1.30, ratio_end
