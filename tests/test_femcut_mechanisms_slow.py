"""femcut mechanisms at coarse fidelity (minutes): the verification numbers of the mechanisms issue.

Marked slow: `NUMBA_NUM_THREADS=1 pytest -m slow tests/test_femcut_mechanisms_slow.py -s` (each test
prints what it measured). Layer b of the reference study throughout. The material is Material.from_lab
with layer b's values (its model UCS, the Drucker-Prager onset 2 c cos(phi) / (1 - sin(phi)) with c = 4.70 MPa
and phi = 42.52 deg, is 21.37 MPa: the lab's 21.35), except for the F-max of worn picks, which uses the
coarse calibration like the indentation benchmarks.
"""
import math

import numpy as np
import pytest

import femcut
from femcut import Joints, Material, Moisture, Pick, Rate, Wear, IndentationSetup, virtual_test

LAB_B = dict(density=2750.0, young=3.10e9, poisson=0.22, ucs=21.35e6, bts=4.13e6, cohesion=4.70e6,
             friction_angle_deg=42.52)
K_R = 0.77          # layer b's softening coefficient (saturated UCS / dry UCS)
UCS_HEIGHT = 0.10   # the virtual UCS cylinder (calibrate.FIDELITY_TESTS: 50 x 100 mm at every fidelity)


def rock_b():
    lab = dict(LAB_B)
    lab.pop("ucs")
    return Material.from_lab(**lab)


def lab_test(kind, mechanisms=(), confining_stress=0.0, material=None):
    return virtual_test(material or rock_b(), kind, confining_stress=confining_stress, mechanisms=mechanisms,
                        resolution=1e-3, fidelity="coarse")


@pytest.mark.slow
def test_triaxial_friction_angle_within_3_degrees():
    """sigma1 = sigma0 + k sigma3 fitted to the virtual triaxial peaks at 0, 5 and 10 MPa; phi = asin((k-1)/(k+1))
    within 3 deg of the lab's 42.52 (the issue's bound). The Drucker-Prager cone is fitted to Mohr-Coulomb's
    compressive meridian, i.e. to exactly this stress path, so what is tested is that the preloaded lateral
    pressure reaches the specimen as sigma2 = sigma3 and that the peak follows the onset."""
    s3 = np.array([0.0, 5e6, 10e6])
    peaks = np.array([lab_test("triaxial", confining_stress=s).peak for s in s3])
    k, sigma0 = np.polyfit(s3, peaks, 1)
    phi = math.degrees(math.asin((k - 1) / (k + 1)))
    print(f"\ntriaxial layer b coarse: sigma1 = {[round(p / 1e6, 3) for p in peaks]} MPa at sigma3 = 0, 5, 10 MPa; "
          f"sigma0 = {sigma0 / 1e6:.3f} MPa, k = {k:.3f}, phi = {phi:.2f} deg")
    assert abs(phi - 42.52) < 3.0, (peaks, k, phi)


@pytest.mark.slow
def test_hoek_brown_triaxial_follows_its_envelope_within_2_percent():
    """With Material.hoek_brown_m = UCS/BTS - BTS/UCS (4.98 for b) the virtual triaxial peaks at 0, 5 and 10 MPa
    lie on s1 = s3 + fc sqrt(m s3 / fc + 1), fc the model's UCS: the law's onset reaches the specimen as the
    peak, as for Drucker-Prager above (2 %: the peak comes a few steps after the onset). The line through them
    reads phi = 27.9 deg, not Table 3's 42.5: that angle is UCS/BTS (docs/physics.md, Shear envelope)."""
    import dataclasses
    rock = dataclasses.replace(rock_b(), hoek_brown_m=21.35 / 4.13 - 4.13 / 21.35)
    s3 = np.array([0.0, 5e6, 10e6])
    peaks = np.array([lab_test("triaxial", confining_stress=s, material=rock).peak for s in s3])
    fc, m = rock.compressive_strength, rock.hoek_brown_m
    envelope = s3 + fc * np.sqrt(m * s3 / fc + 1.0)
    k = np.polyfit(s3, peaks, 1)[0]
    phi = math.degrees(math.asin((k - 1) / (k + 1)))
    print(f"\nHoek-Brown triaxial layer b coarse: sigma1 = {[round(float(p) / 1e6, 3) for p in peaks]} MPa against "
          f"{[round(float(p) / 1e6, 3) for p in envelope]}; phi of the line = {phi:.2f} deg")
    np.testing.assert_allclose(peaks, envelope, rtol=0.02)


@pytest.mark.slow
def test_saturated_ucs_is_k_r_times_dry_within_5_percent():
    """Saturated (s = 1, exponent 1) over dry virtual UCS = K_R = 0.77 within 5 % (the issue's bound).
    Moisture scales tensile strength and cohesion only, so the Drucker-Prager onset scales exactly; the
    crack band (G_c fixed) makes the post-onset part of the curve differ a little."""
    dry = lab_test("ucs").peak
    wet = lab_test("ucs", (Moisture(softening_coefficient=K_R, saturation=1.0),)).peak
    print(f"\nmoisture layer b coarse: UCS dry {dry / 1e6:.3f} MPa, saturated {wet / 1e6:.3f} MPa, "
          f"ratio {wet / dry:.4f} (K_R {K_R})")
    assert abs(wet / dry / K_R - 1) < 0.05, (dry, wet)


JOINT_FRICTION = 30.0
JOINT_COHESION = 1.0e6   # > 0 so that the slip strength is not zero


def jaeger(beta_deg, intact, c=JOINT_COHESION, phi=JOINT_FRICTION, sigma3=0.0):
    """Jaeger's single plane of weakness: the strength is the smaller of the intact UCS and the joint slip
    strength 2 (c + s3 tan phi) / ((1 - tan phi cot bn) sin 2 bn) + s3, bn the normal-to-axis angle; no slip
    (intact strength) where the denominator is not positive (bn <= phi or bn = 90 deg)."""
    bn = math.radians(90.0 - beta_deg)
    tp = math.tan(math.radians(phi))
    if bn <= 0.0 or bn >= math.pi / 2:
        return intact
    den = (1.0 - tp / math.tan(bn)) * math.sin(2 * bn)
    return intact if den <= 0 else min(intact, 2 * (c + sigma3 * tp) / den + sigma3)


def centred_joint(beta_deg):
    """One joint through the cylinder's centre at beta to the load axis (z): dip = 90 - beta, spacing far
    larger than the specimen so that the plane through the centre is the only one."""
    dip = 90.0 - beta_deg
    n_z = math.cos(math.radians(dip))
    return Joints(spacing=10.0, dip_deg=dip, strike_deg=0.0, friction_angle_deg=JOINT_FRICTION,
                  cohesion=JOINT_COHESION, offset=n_z * UCS_HEIGHT / 2)


@pytest.mark.slow
def test_single_joint_ucs_follows_jaeger_within_15_percent():
    """UCS of a cylinder with one joint at beta = 0, 30, 45, 60, 75, 90 deg to the load axis against Jaeger's
    single plane of weakness, within 15 % (the issue's bound: the joint is a band of cut elements, one element
    thick, not a plane)."""
    intact = lab_test("ucs").peak
    rows = []
    for beta in (0, 30, 45, 60, 75, 90):
        got = lab_test("ucs", (centred_joint(beta),)).peak
        rows.append((beta, got, jaeger(beta, intact)))
    print("\njoint UCS layer b coarse (c_j 1 MPa, phi_j 30 deg): intact %.3f MPa" % (intact / 1e6))
    for beta, got, want in rows:
        print(f"  beta {beta:2d}: {got / 1e6:7.3f} MPa, Jaeger {want / 1e6:7.3f}, ratio {got / want:.3f}")
    bad = [(b, g / w) for b, g, w in rows if abs(g / w - 1) >= 0.15]
    assert not bad, bad


@pytest.mark.slow
def test_brazilian_disc_split_by_a_joint_along_the_loaded_diameter_follows_the_half_disc_solution():
    """A joint without tension along the loaded diameter (the plane x = 0 of the disc: dip 90, strike 0, offset
    0) opens at once, and the disc carries load as two half-discs bent by the load on their flat sides. The
    elastic first-crack expectation (compare.verification.split_disc_ratios, for femcut's 6 deg frictionless
    strip) puts the Eq. 2 strength between the load at which the tension one element (2.5 mm, 0.1 R) from the
    loaded ends reaches the strength, 0.27 of intact, and the load at which the outer arc's midpoint does, 0.55.
    The test allows 15 % beyond either end, as for Jaeger."""
    from compare.verification import split_disc_ratios
    from femcut.virtual_tests import VirtualTestSetup
    vt = VirtualTestSetup()
    want = split_disc_ratios(vt.strip_half_angle_deg, rock_b().poisson, near=vt.bts_element / (vt.diameter / 2))
    intact = lab_test("bts").peak
    joint = Joints(spacing=10.0, dip_deg=90.0, strike_deg=0.0, friction_angle_deg=JOINT_FRICTION, offset=0.0)
    jointed = lab_test("bts", (joint,)).peak
    ratio = jointed / intact
    print(f"\nBrazilian layer b coarse: intact {intact / 1e6:.3f} MPa, joint along the loaded diameter "
          f"{jointed / 1e6:.3f} MPa ({ratio:.3f} of intact; half-disc expectation {want['near_load']:.3f} near "
          f"the load to {want['arc_midpoint']:.3f} at the arc's midpoint)")
    assert 0.85 * want["near_load"] <= ratio <= 1.15 * want["arc_midpoint"], (ratio, want)


# --------------------------------------------------------------------------------------------------- wear
HERTZ_TIP = 3e-3
HERTZ_SETUP = IndentationSetup(model_region=(0.024, 0.024, 0.016), edge_distance=0.012, resolution=0.25e-3,
                               fine_half_width=3e-3, fine_depth=3e-3, velocity=0.25, stop_after_drop=False,
                               snapshots=1)


@pytest.mark.slow
def test_elastic_sphere_tip_below_tangency_follows_hertz_within_15_percent():
    """Elastic indentation by the 80 deg cone with a 3 mm tip sphere, below the tangency depth
    h_t = r_t (1 - sin(alpha)) = 1.07 mm, against Hertz F = 4/3 E* R^0.5 h^1.5, E* = E / (1 - nu^2) (rigid
    indenter), within 15 % (the issue's bound) for 0.3 h_t <= h <= 0.9 h_t. Resolution 0.25 mm: the contact
    radius sqrt(R h) is 1.0-1.7 mm there, 4-7 elements. The 24 x 24 x 16 mm region with its base fixed is not a
    half-space (stiffer below, softer at the free sides), and the penalty contact lets the pick in by a
    fraction of an element: both are inside the bound, not removed."""
    rock = rock_b()
    alpha = math.radians(Pick().tip_angle_deg / 2)
    h_t = HERTZ_TIP * (1 - math.sin(alpha))
    setup = dataclasses_replace(HERTZ_SETUP, max_depth=0.9 * h_t)
    res = femcut.run_indentation(rock, Pick(), setup, mechanisms=(Wear(tip_radius=HERTZ_TIP),), elastic=True)
    e_star = rock.young / (1 - rock.poisson ** 2)
    h = res.displacement
    sel = (h >= 0.3 * h_t) & (h <= 0.9 * h_t)
    hertz = 4.0 / 3.0 * e_star * math.sqrt(HERTZ_TIP) * h[sel] ** 1.5
    ratio = res.force_cutting[sel] / hertz
    print(f"\nHertz, r_t 3 mm, 0.25 mm elements ({res.n_bodies} tets): F/F_Hertz from {ratio.min():.3f} to "
          f"{ratio.max():.3f} over h = {0.3 * h_t * 1e3:.2f}-{0.9 * h_t * 1e3:.2f} mm; at 0.5 h_t "
          f"{np.interp(0.5 * h_t, h[sel], ratio):.3f}, at 0.9 h_t {ratio[-1]:.3f}")
    assert np.all(np.abs(ratio - 1) < 0.15), (ratio.min(), ratio.max())


def dataclasses_replace(obj, **kw):
    import dataclasses
    return dataclasses.replace(obj, **kw)


@pytest.fixture(scope="module")
def calibrated_b():
    return femcut.calibrate(**LAB_B, resolution=1e-3, fidelity="coarse").material


@pytest.mark.slow
def test_worn_tip_fmax_grows_with_tip_radius(calibrated_b):
    """Indentation F-max of layer b (coarse calibration, 1 mm elements, max depth 8 mm, F-max to the first
    chip by compare's rule) for tip radii 0.5, 1 and 2 mm: a blunter tip spreads the load, so F-max grows."""
    from compare.metrics import indentation_fmax
    setup = IndentationSetup(resolution=1e-3, max_depth=8e-3)
    fmax = []
    for rt in (0.5e-3, 1e-3, 2e-3):
        res = femcut.run_indentation(calibrated_b, Pick(), setup, mechanisms=(Wear(tip_radius=rt),))
        f, _, chipped = indentation_fmax(res.force_cutting, 0.3, res.chip_volume, setup.min_chip_volume)
        fmax.append((rt, f, chipped, float(res.displacement[-1])))
    print("\nworn tip F-max, layer b coarse: " + "; ".join(
        f"r_t {rt * 1e3:.1f} mm: {f / 1e3:.3f} kN (chip {'yes' if c else 'no'}, depth run {d * 1e3:.2f} mm)"
        for rt, f, c, d in fmax))
    assert fmax[0][1] < fmax[1][1] < fmax[2][1], fmax


# --------------------------------------------------------------------------------------------------- rate
@pytest.mark.slow
def test_rate_sensitivity_recovered_within_10_percent():
    """Virtual UCS at 0.001, 0.01, 0.1 and 1 mm/s (reference 0.01 mm/s, theta 0.05 per decade): the slope of
    UCS / UCS_ref against log10(rate / rate_ref) is theta within 10 % (the issue's bound)."""
    theta, ref = 0.05, 1e-5
    rates = np.array([1e-6, 1e-5, 1e-4, 1e-3])
    ucs = np.array([lab_test("ucs", (Rate(loading_rate=r, reference_rate=ref, sensitivity=theta),)).peak
                    for r in rates])
    u_ref = ucs[1]
    slope = np.polyfit(np.log10(rates / ref), ucs / u_ref, 1)[0]
    print(f"\nrate layer b coarse: UCS {[round(u / 1e6, 3) for u in ucs]} MPa at {list(rates * 1e3)} mm/s; "
          f"slope {slope:.4f} per decade (theta {theta})")
    assert abs(slope / theta - 1) < 0.10, (ucs, slope)
