"""Virtual laboratory tests on meshed specimens: uniaxial compression (UCS, E) and Brazilian disc (BTS).

Both are displacement controlled through prescribed nodal velocities (frictionless platens for the UCS:
only the axial velocity is prescribed; loading strips over a small arc for the Brazilian disc, as the
ISRM jaws load it), with Cundall local damping 0.7 for quasi-static response. The loading rate is set
in wave transits: the peak is reached after about `transits` times the time a P wave needs to cross the
specimen, slow enough that inertia is a few percent of the peak force at most.

`virtual_test` is the contract's entry (docs/mechanisms.md): kind `ucs`, `bts` or `triaxial` (the UCS
cylinder with the confining stress as a pressure on its curved surface and on its top platen, applied and
held before the axial load: mechanisms/confinement.py), with the mechanisms that change the rock (moisture,
rate: the strengths; joints: joint elements in the specimen). Confinement and wear are conditions of the
pick tests; a virtual test ignores them and says so in `info`.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import mechanisms as mech_
from .discretise import discretise
from .material import Material
from .mechanisms import confinement as confinement_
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
    joint_elements: int = 0


def _load_until_drop(sim, loaded, axis, length, max_strain, stop_fraction, chunk=5, u0=0.0):
    """Step until the load drops below stop_fraction of its peak or max_strain is passed.

    The load is sampled every `chunk` steps, and the strength is the largest sample. Sampled every 50 steps,
    the peaks of the rate check's four UCS tests were 0.4-1.1 % off the Drucker-Prager onset, above it where
    the curve fell gently past its peak and below it where it fell steeply, so the check's slope came out
    12.5 % low. Every 5 steps costs no measurable time (a coarse UCS of b: about 3 s either way, 21.373 MPa
    against 21.327 MPa every 50 steps).

    The load is what the supports push with on the loaded nodes, -f_int = res there (the nodes move at
    the prescribed velocity, so inertia does not enter); compression of the specimen counts positive.
    With external forces on the loaded nodes (the triaxial cell's pressure on the platen) res includes
    them: the load is then the deviator's. The strain counts from the mean displacement u0 of the loaded
    nodes when the axial loading starts.
    """
    strain, force = [], []
    peak = 0.0
    while True:
        sim.run_chunk(chunk, chunk)
        f = float(sim.res[loaded, axis].sum())
        e = float(-(sim.u[loaded, axis].mean() - u0)) / length
        strain.append(e)
        force.append(f)
        peak = max(peak, f)
        if (peak > 0 and f < stop_fraction * peak) or e > max_strain:
            break
    return np.array(strain), np.array(force)


def _set_joints(sim, joints, elastic):
    if joints is None or elastic:
        return 0
    jn = joints.element_normals(sim.disc.points, sim.disc.conn)
    sim.set_joints(jn, *joints.kernel_params())
    return int(jn[:, 3].sum())


def ucs_test(material: Material, vt: VirtualTestSetup = VirtualTestSetup(), elastic=False,
             max_strain=None, confining_stress=0.0, joints=None, seed=0) -> TestResult:
    """Uniaxial compression; with `confining_stress` (Pa, compression positive) the triaxial test: the
    pressure on the curved surface and the top platen is ramped up and held first (the top free in z),
    then the top is driven down. `stress` is then sigma1 = the platen's deviator + sigma3, `strength` its
    largest value, `young` the secant of the deviator between 20 and 50 % of its peak, and `strain` counts
    from the start of the axial loading. `joints` (mechanisms.Joints) puts joint elements in the cylinder
    (axis z, base centre at the origin). `seed` draws a heterogeneous material's element strengths."""
    mesh = extruded_disc(vt.diameter / 2, vt.ucs_height, vt.ucs_element)
    d = discretise(mesh)
    sim = Simulation(d, material, elastic=elastic, damping=vt.damping, dt_safety=vt.dt_safety, seed=seed)
    n_joint = _set_joints(sim, joints, elastic)
    x = d.points
    top = np.nonzero(x[:, 2] > vt.ucs_height - 1e-9)[0]
    bottom = np.nonzero(x[:, 2] < 1e-9)[0]
    centre = bottom[np.argmin(np.hypot(x[bottom, 0], x[bottom, 1]))]
    s3 = float(confining_stress)
    sin_phi = math.sin(math.radians(material.friction_angle_deg))
    expected = (material.compressive_strength + (1 + sin_phi) / (1 - sin_phi) * s3) / material.young
    speed = expected * vt.ucs_height / (vt.transits * vt.ucs_height / sim.wave_speed)
    sim.prescribe(bottom, 2, 0.0)
    sim.prescribe([centre], 0)
    sim.prescribe([centre], 1)
    area = float(d.vol.sum()) / vt.ucs_height  # the mesh's own section (a polygon inside the circle)
    u0 = 0.0
    if s3 != 0.0:
        forces, top_area = confinement_.cylinder_forces(x, d.conn, s3, vt.ucs_height, top=True)
        confinement_.preload(sim, forces, vt.ucs_height)
        area = top_area   # the area the platen pressure acts on (the same polygon)
        u0 = float(sim.u[top, 2].mean())
    sim.prescribe(top, 2, -speed)
    sim.ramp_time = 2 * vt.ucs_height / sim.wave_speed
    strain, force = _load_until_drop(sim, top, 2, vt.ucs_height, max_strain or 3 * expected, vt.stop_fraction,
                                     u0=u0)
    deviator = force / area
    young = _secant_modulus(strain, deviator, float(deviator.max()))
    stress = deviator + s3
    res = TestResult(float(stress.max()), young, strain, stress, sim.steps, d.n_elements)
    res.joint_elements = n_joint
    return res


def _secant_modulus(strain, stress, peak):
    """Slope of the stress-strain curve between 20 % and 50 % of the peak (the lab's usual range)."""
    sel = (stress >= 0.2 * peak) & (stress <= 0.5 * peak)
    i_peak = int(np.argmax(stress))
    sel[i_peak:] = False
    if sel.sum() < 2:
        return float("nan")
    return float(np.polyfit(strain[sel], stress[sel], 1)[0])


def brazilian_test(material: Material, vt: VirtualTestSetup = VirtualTestSetup(), elastic=False,
                   joints=None, seed=0) -> TestResult:
    """Brazilian disc: axis z (thickness from z = 0), loaded along y, centre at the origin. `seed` as for
    `ucs_test`."""
    r = vt.diameter / 2
    n_layers = max(3, round(vt.bts_thickness / (3 * vt.bts_element)))
    mesh = extruded_disc(r, vt.bts_thickness, vt.bts_element, n_layers=n_layers)
    d = discretise(mesh)
    sim = Simulation(d, material, elastic=elastic, damping=vt.damping, dt_safety=vt.dt_safety, seed=seed)
    n_joint = _set_joints(sim, joints, elastic)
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
    res = TestResult(float(stress.max()), float("nan"), strain, stress, sim.steps, d.n_elements)
    res.joint_elements = n_joint
    return res


# ------------------------------------------------------------------------------------------------ contract
@dataclasses.dataclass
class LabResult:
    peak: float                      # Pa: the largest axial stress sigma1 (ucs, triaxial); Eq. 2's BTS (bts)
    young: float                     # Pa: secant of the deviator between 20 and 50 % of its peak; nan for bts
    confining_stress: float          # Pa
    strain: np.ndarray
    stress: np.ndarray               # sigma1 (ucs, triaxial) or 2 F / (pi D t) (bts), Pa
    info: dict


KINDS = ("ucs", "bts", "triaxial")


def virtual_test(material: Material, kind: str, *, confining_stress=0.0, mechanisms=(), resolution,
                 fidelity, seed=0, progress=None, bts_strip_half_angle_deg=None) -> LabResult:
    """A virtual lab test of `material` at the fidelity's specimen mesh (calibrate.FIDELITY_TESTS), the
    Brazilian disc loaded over `bts_strip_half_angle_deg` if given (calibrate.virtual_test_setup).

    `resolution` is the cutting-zone resolution, recorded only: the specimens carry their own mesh (as in
    `calibrate`). `seed` draws the element strengths of a heterogeneous material (Material.strength_cov); a
    Joints draws its offset from its own `seed` field (which compare fills from the run's seed) unless its
    `offset` fixes it."""
    from .calibrate import FIDELITY_TESTS, virtual_test_setup     # calibrate imports this module
    if kind not in KINDS:
        raise ValueError(f"kind = {kind!r}: one of {', '.join(KINDS)}")
    if fidelity not in FIDELITY_TESTS:
        raise ValueError(f"fidelity = {fidelity!r}: one of {', '.join(FIDELITY_TESTS)}")
    s3 = float(confining_stress)
    if s3 < 0.0:
        raise ValueError(f"confining_stress = {s3!r} must be >= 0 (compression positive)")
    if kind != "triaxial" and s3 != 0.0:
        raise ValueError(f"confining_stress = {s3!r} is for kind 'triaxial', not {kind!r}")
    mech = mech_.collect(mechanisms)
    mat = mech_.strength_material(material, mech)
    joints = mech.get("joints")
    vt, _ = virtual_test_setup(fidelity, bts_strip_half_angle_deg)
    ignored = [type(mech[k]).__name__ for k in ("confinement", "wear") if k in mech]
    if kind == "bts":
        r = brazilian_test(mat, vt, joints=joints, seed=seed)
    else:
        r = ucs_test(mat, vt, confining_stress=s3, joints=joints, seed=seed)
    if progress:
        progress(r.steps, r.steps, float(r.strain[-1]) if len(r.strain) else 0.0, r.strength, 0.0)
    info = {"kind": kind, "fidelity": fidelity, "resolution_m": float(resolution), "steps": r.steps,
            "n_elements": r.n_elements, "seed": int(seed), "mechanisms": [type(m).__name__ for m in mech_.key(mech)],
            "ignored_mechanisms": ignored, "joint_elements": r.joint_elements,
            "tensile_strength_pa": mat.tensile_strength, "cohesion_pa": mat.cohesion}
    return LabResult(peak=r.strength, young=r.young, confining_stress=s3, strain=r.strain, stress=r.stress,
                     info=info)
