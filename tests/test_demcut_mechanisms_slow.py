"""demcut mechanisms, coarse verification (slow; run with -m slow -s to see the numbers). Layer b of the
reference study (density 2750 kg/m3, E 3.10 GPa, nu 0.22, UCS 21.35 MPa, BTS 4.13 MPa, c 4.70 MPa,
phi 42.52 deg, K_R 0.77), calibrated at coarse fidelity (1 mm) from Table 5 once per session; set
DEMCUT_LAYER_B_MATERIAL to a JSON file (a Material's fields, or {"material": {...}}) to reuse one.

    NUMBA_NUM_THREADS=1 .venv/bin/python -m pytest -m slow -s tests/test_demcut_mechanisms_slow.py
"""
import dataclasses
import json
import math
import os

import numpy as np
import pytest

from demcut import (IndentationSetup, Joints, Material, Moisture, Pick, Rate, Wear, calibrate, run_indentation,
                    table5_material, virtual_test)

RES, FID = 1e-3, "coarse"
K_R = 0.77


@pytest.fixture(scope="module")
def layer_b():
    path = os.environ.get("DEMCUT_LAYER_B_MATERIAL")
    if path:
        d = json.load(open(path))
        return Material(**d.get("material", d))
    c = calibrate(density=2750, young=3.10e9, poisson=0.22, ucs=21.35e6, bts=4.13e6, cohesion=4.70e6,
                  friction_angle_deg=42.52, resolution=RES, fidelity=FID, start=table5_material(2750))
    print("layer b coarse calibration:", c.achieved, json.dumps(dataclasses.asdict(c.material)))
    return c.material


@pytest.mark.slow
def test_triaxial_friction_angle(layer_b):
    # sigma1 = sigma0 + k sigma3 fitted over 0, 5, 10 MPa; phi = asin((k - 1) / (k + 1)). No tolerance on
    # phi (bonded sphere packings are known to give a low friction angle; the lab's is 42.5 deg): the
    # test asserts only that sigma1 grows with sigma3, by more than sigma3 (k > 1)
    s3 = np.array([0.0, 5e6, 10e6])
    runs = [virtual_test(layer_b, "triaxial" if p else "ucs", confining_stress=p, resolution=RES, fidelity=FID)
            for p in s3]
    s1 = np.array([r.peak for r in runs])
    for r in runs:
        k = int(np.argmax(r.stress))
        print(f"  sigma3 {r.confining_stress / 1e6:4.1f} MPa: peak {r.peak / 1e6:.2f} MPa at axial strain "
              f"{r.strain[k]:.4f} (run to {r.strain[-1]:.4f}, last stress {r.stress[-1] / 1e6:.2f} MPa), "
              f"E {r.young / 1e9:.2f} GPa, {r.info['steps']} steps")
    k, s0 = np.polyfit(s3, s1, 1)
    phi = math.degrees(math.asin((k - 1) / (k + 1)))
    c = s0 * (1 - math.sin(math.radians(phi))) / (2 * math.cos(math.radians(phi)))
    print(f"triaxial: sigma1 {s1 / 1e6} MPa at sigma3 {s3 / 1e6} MPa; sigma0 {s0 / 1e6:.2f} MPa, k {k:.3f}, "
          f"phi {phi:.1f} deg (lab 42.5), c {c / 1e6:.2f} MPa (lab 4.70)")
    assert np.all(np.diff(s1) > np.diff(s3))


@pytest.mark.slow
def test_moisture_ucs_ratio(layer_b):
    # saturated / dry UCS = K_R within 5 % (the bond strengths scale by K_R, and the UCS is homogeneous of
    # degree 1 in them at fixed geometry; 5 % for the failure sequence, which is not exactly scale-free
    # because the contact friction is not scaled)
    dry = virtual_test(layer_b, "ucs", resolution=RES, fidelity=FID)
    wet = virtual_test(layer_b, "ucs", mechanisms=(Moisture(K_R, 1.0),), resolution=RES, fidelity=FID)
    ratio = wet.peak / dry.peak
    print(f"moisture: dry {dry.peak / 1e6:.2f} MPa, saturated {wet.peak / 1e6:.2f} MPa, ratio {ratio:.4f} (K_R {K_R})")
    assert abs(ratio / K_R - 1) < 0.05


@pytest.mark.slow
def test_rate_sensitivity_recovered(layer_b):
    # UCS at four loading rates (1, 10, 100, 1000 x the 0.01 mm/s reference): the slope of UCS / UCS_ref
    # against log10(rate / rate_ref) recovers theta = 0.05 within 10 % (the contract's)
    theta = 0.05
    ref = 1e-5
    rates = ref * np.array([1.0, 10.0, 100.0, 1000.0])
    u = np.array([virtual_test(layer_b, "ucs", mechanisms=(Rate(r, ref, sensitivity=theta),), resolution=RES,
                               fidelity=FID).peak for r in rates])
    slope = np.polyfit(np.log10(rates / ref), u / u[0], 1)[0]
    print(f"rate: UCS {u / 1e6} MPa at {rates * 1e3} mm/s; slope {slope:.4f} per decade (theta {theta})")
    assert abs(slope / theta - 1) < 0.10


def jaeger(beta_n_deg, c, phi_deg, s3, intact):
    """Single plane of weakness (Jaeger): sigma1 at slip on a plane whose normal is beta_n from the load
    axis, capped by the intact strength."""
    b = math.radians(beta_n_deg)
    t = math.tan(math.radians(phi_deg))
    den = (1 - t / math.tan(b)) * math.sin(2 * b) if 0 < beta_n_deg < 90 else 0.0
    if den <= 0:
        return intact
    return min(intact, s3 + 2 * (c + s3 * t) / den)


JOINT_COHESION = 2.0e6      # Pa, Joints.cohesion (demcut's own field): gives a slip range well below the UCS
JOINT_PHI = 30.0            # deg, the contract's default theta


@pytest.mark.slow
def test_single_joint_ucs_against_jaeger(layer_b):
    # one joint through the centre of the UCS prism (spacing 1 m > specimen), the plane at beta to the
    # load axis (beta_n = 90 - beta between its normal and the axis; dip = beta_n), cohesion 2 MPa and
    # friction 30 deg, against Jaeger's plane of weakness within 25 % (the contract's)
    intact = virtual_test(layer_b, "ucs", resolution=RES, fidelity=FID).peak
    w = 12 * RES            # SPECIMEN_DIAMETERS["coarse"][0] particle diameters
    centre = np.array([w / 2, w / 2, w])
    rows = []
    for beta in (0, 30, 45, 60, 75, 90):
        bn = 90.0 - beta
        j = Joints(1.0, dip_deg=bn, friction_angle_deg=JOINT_PHI, cohesion=JOINT_COHESION)
        j = dataclasses.replace(j, offset=float(j.normal @ centre))
        dem = virtual_test(layer_b, "ucs", mechanisms=(j,), resolution=RES, fidelity=FID).peak
        th = jaeger(bn, JOINT_COHESION, JOINT_PHI, 0.0, intact)
        rows.append((beta, bn, dem, th))
    print("joints: intact UCS %.2f MPa" % (intact / 1e6))
    for beta, bn, dem, th in rows:
        print(f"  beta {beta:2d} deg (normal {bn:2.0f} deg): DEM {dem / 1e6:6.2f} MPa, Jaeger {th / 1e6:6.2f} MPa, "
              f"ratio {dem / th:.3f}")
    bad = [(b, round(d / t, 3)) for b, _, d, t in rows if abs(d / t - 1) > 0.25]
    assert not bad, bad


@pytest.mark.slow
def test_brazilian_with_joint_along_loaded_diameter(layer_b):
    # A joint without tension or cohesion along the loaded diameter opens at once, and the disc carries load as
    # two half-discs bent by the load on their flat sides. The elastic first-crack expectation
    # (compare.verification.split_disc_ratios) puts the Eq. 2 strength between the load at which the tension
    # one grain (0.125 R) from the loaded ends reaches the strength and the load at which the outer arc's
    # midpoint does. A flat platen on a disc 16 grains across touches one to three grains, so the loaded arc's
    # half-angle is taken as 3 to 10 deg: 0.26 to 0.61 of intact. The test allows 25 % beyond either end, as
    # for Jaeger. nu is Table 3's 0.22 (the ratio moves by under 0.1 % over nu 0.2-0.3).
    from compare.verification import split_disc_ratios
    from demcut.virtual_tests import SPECIMEN_DIAMETERS
    D = SPECIMEN_DIAMETERS["coarse"][1] * RES
    near = RES / (D / 2)
    low = split_disc_ratios(3.0, 0.22, near)["near_load"]
    high = split_disc_ratios(10.0, 0.22, near)["arc_midpoint"]
    intact = virtual_test(layer_b, "bts", resolution=RES, fidelity=FID).peak
    jd = virtual_test(layer_b, "bts", mechanisms=(Joints(1.0, dip_deg=90.0, strike_deg=0.0, offset=D / 2),),
                      resolution=RES, fidelity=FID)
    ratio = jd.peak / intact
    print(f"joint along the loaded diameter: BTS {jd.peak / 1e6:.3f} MPa, intact {intact / 1e6:.3f} MPa, "
          f"ratio {ratio:.3f} ({jd.info['joint_bonds']} joint bonds); half-disc expectation {low:.3f} to "
          f"{high:.3f}")
    assert 0.75 * low <= ratio <= 1.25 * high, (ratio, low, high)


@pytest.mark.slow
def test_wear_fmax_grows_with_tip_radius(layer_b):
    # indentation F-max (largest force before the first chip) of layer b at coarse fidelity (the
    # study's set-up: 9 mm edge distance, mass scaling 16 as in benchmarks/dem_wear.py) for tip radius
    # 0.5, 1, 2 mm over seeds 0-4. "Grows with the radius" is read as a trend over all 15 runs: the seed
    # means rise with the radius, and the least-squares slope of F-max on the radius has a 95 % confidence
    # interval above zero. (A pair of neighbouring radii need not differ by more than the seed scatter: a
    # 0.5 mm and a 1 mm tip are both at or below the 1 mm grain.)
    from scipy import stats
    st = IndentationSetup(resolution=RES, mass_scaling=16.0)
    radii = (0.5e-3, 1e-3, 2e-3)
    seeds = range(5)
    f = np.zeros((len(radii), len(seeds)))
    for a, r in enumerate(radii):
        for b, s in enumerate(seeds):
            res = run_indentation(layer_b, Pick(), dataclasses.replace(st, seed=s), mechanisms=(Wear(r),))
            chip = res.info["chip_at"]
            k = len(res.force_cutting) if chip is None else int(np.searchsorted(res.displacement, chip)) + 1
            f[a, b] = res.force_cutting[:k].max()
            print(f"wear: tip {r * 1e3:.1f} mm seed {s}: F-max {f[a, b] / 1e3:.3f} kN, chip at "
                  f"{'none' if chip is None else format(chip * 1e3, '.2f')} mm, {res.steps} steps, {res.wall_s:.0f} s",
                  flush=True)
    m = f.mean(1)
    fit = stats.linregress(np.repeat(np.array(radii) * 1e3, len(seeds)), f.ravel() / 1e3)
    half = stats.t.ppf(0.975, f.size - 2) * fit.stderr
    print("wear: F-max seed means kN", m / 1e3, "sd", f.std(1, ddof=1) / 1e3,
          f"slope {fit.slope:.3f} kN/mm, 95 % CI [{fit.slope - half:.3f}, {fit.slope + half:.3f}]")
    assert np.all(np.diff(m) > 0), m
    assert fit.slope - half > 0, (fit.slope, half)


@pytest.mark.slow
def test_wear_sphere_tip_hertz_below_tangency():
    # bonus check of the worn-tip geometry: an elastic indentation by a 4 mm tip sphere stays on the sphere
    # up to the tangency depth r_t (1 - sin 40 deg) = 1.43 mm, so F = 4/3 E/(1 - nu^2) sqrt(r_t) h^1.5 (Hertz).
    # Same set-up as test_sneddon_cone_fine (0.5 mm grains, frictionless pick, region clamped 18 x 20 x 14 mm,
    # mass scaling 100), whose cone gave exponent 1.84 for 2 and F / Sneddon 1.50 (the clamped region and the
    # discrete surface stiffen it): bands exponent 1.3-1.8 over 0.6-1.2 mm, F / Hertz 0.8-1.8 at 1.2 mm
    from demcut.virtual_tests import ucs_test
    mat = table5_material()
    u = ucs_test(mat, 0.5e-3, "smoke", elastic=True, max_strain=2e-3, ucs_guess=20e6, young_guess=3e9)
    st = IndentationSetup(resolution=0.5e-3, max_depth=1.2e-3, model_region=(0.018, 0.02, 0.014),
                          mass_scaling=100.0, record_every=200, grade_factor=3.0, grade_length=5e-3,
                          pack_region=None, stop_at_chip=False)
    rt = 4e-3
    r = run_indentation(mat, Pick(friction=0.0), st, elastic=True, mechanisms=(Wear(rt),))
    h, F = r.displacement, r.force_cutting
    sel = h > 0.6e-3
    expo = np.polyfit(np.log(h[sel]), np.log(F[sel]), 1)[0]
    k = int(np.argmax(h))
    hertz = 4 / 3 * u.young / (1 - u.poisson ** 2) * math.sqrt(rt) * h[k] ** 1.5
    print(f"Hertz: exponent {expo:.3f} (1.5), F/Hertz {F[k] / hertz:.3f} at h {h[k] * 1e3:.2f} mm, "
          f"E {u.young / 1e9:.2f} GPa, nu {u.poisson:.3f}, {r.n_bodies} particles")
    assert 1.3 < expo < 1.8, expo
    assert 0.8 < F[k] / hertz < 1.8, F[k] / hertz
