"""Virtual laboratory tests on meshed specimens: uniaxial compression (UCS, E) and Brazilian disc (BTS).

Both are displacement controlled through prescribed nodal velocities (frictionless platens for the UCS:
only the axial velocity is prescribed; loading strips over a small arc for the Brazilian disc, as the
ISRM jaws load it), with Cundall local damping 0.7 for quasi-static response. The loading rate is set
in wave transits: the peak is reached after about `transits` times the time a P wave needs to cross the
specimen, slow enough that inertia is a few percent of the peak force at most.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .discretise import discretise
from .material import Material
from .mesh import extruded_disc
from .simulation import Simulation


@dataclasses.dataclass(frozen=True)
class VirtualTestSetup:
    diameter: float = 0.05
    ucs_height: float = 0.10
    bts_thickness: float = 0.025
    ucs_element: float = 6e-3        # the UCS field is homogeneous: a coarse mesh carries it exactly
    bts_element: float = 2.5e-3
    transits: float = 25.0           # loading time to the expected peak, in P-wave transits
    damping: float = 0.7
    strip_half_angle_deg: float = 6.0
    stop_fraction: float = 0.7       # stop once the force has dropped below this fraction of the peak
    dt_safety: float = 0.5           # Cundall damping acts per step: more steps per transit, closer to static


@dataclasses.dataclass
class TestResult:
    strength: float                  # Pa
    young: float                     # Pa (UCS only; nan for the Brazilian)
    strain: np.ndarray
    stress: np.ndarray
    steps: int
    n_elements: int


def _load_until_drop(sim, loaded, axis, length, max_strain, stop_fraction, chunk=50):
    """Step until the load drops below stop_fraction of its peak or max_strain is passed.

    The load is what the supports push with on the loaded nodes, -f_int = res there (the nodes move at
    the prescribed velocity, so inertia does not enter); compression of the specimen counts positive.
    """
    strain, force = [], []
    peak = 0.0
    while True:
        sim.run_chunk(chunk, chunk)
        f = float(sim.res[loaded, axis].sum())
        e = float(-sim.u[loaded, axis].mean()) / length
        strain.append(e)
        force.append(f)
        peak = max(peak, f)
        if (peak > 0 and f < stop_fraction * peak) or e > max_strain:
            break
    return np.array(strain), np.array(force)


def ucs_test(material: Material, vt: VirtualTestSetup = VirtualTestSetup(), elastic=False,
             max_strain=None) -> TestResult:
    mesh = extruded_disc(vt.diameter / 2, vt.ucs_height, vt.ucs_element)
    d = discretise(mesh)
    sim = Simulation(d, material, elastic=elastic, damping=vt.damping, dt_safety=vt.dt_safety)
    x = d.points
    top = np.nonzero(x[:, 2] > vt.ucs_height - 1e-9)[0]
    bottom = np.nonzero(x[:, 2] < 1e-9)[0]
    centre = bottom[np.argmin(np.hypot(x[bottom, 0], x[bottom, 1]))]
    expected = material.compressive_strength / material.young
    speed = expected * vt.ucs_height / (vt.transits * vt.ucs_height / sim.wave_speed)
    sim.prescribe(top, 2, -speed)
    sim.prescribe(bottom, 2, 0.0)
    sim.prescribe([centre], 0)
    sim.prescribe([centre], 1)
    sim.ramp_time = 2 * vt.ucs_height / sim.wave_speed
    area = float(d.vol.sum()) / vt.ucs_height  # the mesh's own section (a polygon inside the circle)
    strain, force = _load_until_drop(sim, top, 2, vt.ucs_height, max_strain or 3 * expected, vt.stop_fraction)
    stress = force / area
    peak = float(stress.max())
    young = _secant_modulus(strain, stress, peak)
    return TestResult(peak, young, strain, stress, sim.steps, d.n_elements)


def _secant_modulus(strain, stress, peak):
    """Slope of the stress-strain curve between 20 % and 50 % of the peak (the lab's usual range)."""
    sel = (stress >= 0.2 * peak) & (stress <= 0.5 * peak)
    i_peak = int(np.argmax(stress))
    sel[i_peak:] = False
    if sel.sum() < 2:
        return float("nan")
    return float(np.polyfit(strain[sel], stress[sel], 1)[0])


def brazilian_test(material: Material, vt: VirtualTestSetup = VirtualTestSetup(), elastic=False) -> TestResult:
    r = vt.diameter / 2
    n_layers = max(3, round(vt.bts_thickness / (3 * vt.bts_element)))
    mesh = extruded_disc(r, vt.bts_thickness, vt.bts_element, n_layers=n_layers)
    d = discretise(mesh)
    sim = Simulation(d, material, elastic=elastic, damping=vt.damping, dt_safety=vt.dt_safety)
    x = d.points
    rad = np.hypot(x[:, 0], x[:, 1])
    rim = rad > r - 1e-9
    ang = np.degrees(np.arctan2(np.abs(x[:, 0]), np.abs(x[:, 1])))
    beta = vt.strip_half_angle_deg
    top = np.nonzero(rim & (x[:, 1] > 0) & (ang <= beta))[0]
    bottom = np.nonzero(rim & (x[:, 1] < 0) & (ang <= beta))[0]
    # The disc fails at sigma_t ~ ft in the centre; the diametral strain there is about 3 ft / E over
    # the diameter (elastic solution), a rough target for the loading rate.
    expected = 3 * material.tensile_strength / material.young
    speed = expected * vt.diameter / (vt.transits * vt.diameter / sim.wave_speed)
    sim.prescribe(top, 1, -speed)
    sim.prescribe(bottom, 1, 0.0)
    b0 = bottom[np.argmin(np.abs(x[bottom, 0]) + np.abs(x[bottom, 2] - vt.bts_thickness / 2))]
    sim.prescribe([b0], 0)
    sim.prescribe([b0], 2)
    sim.ramp_time = 2 * vt.diameter / sim.wave_speed
    strain, force = _load_until_drop(sim, top, 1, vt.diameter, 5 * expected if not elastic else expected,
                                     vt.stop_fraction)
    stress = 2 * force / (math.pi * vt.diameter * vt.bts_thickness)
    return TestResult(float(stress.max()), float("nan"), strain, stress, sim.steps, d.n_elements)
