"""femcut damage law: the stress split and the crack-band energy, checked element by element."""
import numpy as np
import pytest
from numba import njit

from femcut.damage import sym_eigvals, update_stress
from femcut.explicit import elastic_trial
from femcut.material import Material

LAYER_B = dict(density=2750.0, young=3.10e9, poisson=0.22, bts=4.13e6, cohesion=4.70e6, friction_angle_deg=42.52)


@njit
def _update(eps, prm, eprop, kt, kc, dt, dc, crack):
    return update_stress(0, eps, prm, eprop, kt, kc, dt, dc, crack)


@pytest.fixture(scope="module")
def rock():
    return Material.from_lab(**LAYER_B)


def test_stress_split_matches_spectral_decomposition(rock):
    """(1 - d_t) s_+ + (1 - d_c) s_- built from eigenvalues and one projector equals the eigenvector
    construction to round-off (1e-9 relative) for random strains of every sign pattern."""
    lam, mu = rock.lame
    prm = rock.kernel_params()
    rng = np.random.default_rng(1)
    for _ in range(500):
        e = rng.normal(size=(3, 3)) * 1e-3
        e = 0.5 * (e + e.T)
        eps = (e[0, 0], e[1, 1], e[2, 2], e[0, 1], e[0, 2], e[1, 2])
        # histories far above the state: the damage stays at the values set here
        s, _ = _update(eps, prm, np.array([[1e-3, 1.0]]), np.array([1.0]), np.array([1.0]), np.array([0.3]),
                       np.array([0.7]), np.zeros(1, np.int8))
        sig = lam * np.trace(e) * np.eye(3) + 2 * mu * e
        w, v = np.linalg.eigh(sig)
        ref = 0.7 * (v * np.maximum(w, 0)) @ v.T + 0.3 * (v * np.minimum(w, 0)) @ v.T
        got = np.array([[s[0], s[3], s[4]], [s[3], s[1], s[5]], [s[4], s[5], s[2]]])
        assert np.abs(got - ref).max() <= 1e-9 * np.abs(ref).max()
        assert np.allclose(sorted(sym_eigvals(*sig[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]])), w,
                           atol=1e-9 * np.abs(w).max())


def test_crushed_rock_keeps_pressure_and_frictional_shear(rock):
    """crushed_keeps_pressure: nominal stress = w_t s_+ + p_- I + w dev(s_-), with w_t = 1 - d_t while
    d_c < d_crit and 0 once crushed, and w = max(1 - d_c, min(1, a |I1(s_-)| / sqrt(J2(s_-)))) (cohesionless
    Drucker-Prager): checked against an eigenvector construction for random strains of every sign pattern, for
    a crushed element and for one short of it; no damage erosion."""
    import dataclasses
    crushed = dataclasses.replace(rock, crushed_keeps_pressure=True)
    lam, mu = rock.lame
    a = rock.drucker_prager[0]
    prm = crushed.kernel_params()
    rng = np.random.default_rng(2)
    for k in range(500):
        dc = 0.995 if k % 2 else 0.6          # past d_crit (0.99): crushed; short of it: tension kept
        e = rng.normal(size=(3, 3)) * 1e-3 + rng.normal() * 1e-3 * np.eye(3)
        e = 0.5 * (e + e.T)
        eps = (e[0, 0], e[1, 1], e[2, 2], e[0, 1], e[0, 2], e[1, 2])
        s, cause = _update(eps, prm, np.array([[1e-3, 1.0]]), np.array([1.0]), np.array([1.0]), np.array([0.3]),
                           np.array([dc]), np.zeros(1, np.int8))
        assert cause == 0                    # d_c past d_crit does not erode: the element still carries
        sig = lam * np.trace(e) * np.eye(3) + 2 * mu * e
        w, v = np.linalg.eigh(sig)
        minus = (v * np.minimum(w, 0)) @ v.T
        pm = np.trace(minus) / 3
        dev = minus - pm * np.eye(3)
        j2 = 0.5 * np.sum(dev * dev)
        keep = 1.0 if j2 == 0 else max(1 - dc, min(1.0, a * abs(3 * pm) / np.sqrt(j2)))
        wt = 0.0 if dc >= rock.critical_damage else 1 - 0.3
        ref = wt * (v * np.maximum(w, 0)) @ v.T + pm * np.eye(3) + keep * dev
        got = np.array([[s[0], s[3], s[4]], [s[3], s[1], s[5]], [s[4], s[5], s[2]]])
        assert np.abs(got - ref).max() <= 1e-9 * np.abs(sig).max()


@pytest.mark.parametrize("band, factor", [(0.5e-3, 1.0), (2e-3, 1.0), (8e-3, 1.0), (2e-3, 0.6)])
def test_crack_band_dissipates_fracture_energy(rock, band, factor):
    """Uniaxial tension of one element to full damage: the area under stress-strain times the band
    length is G_f whatever the element size (the point of the crack band), and whatever the element's strength
    factor (heterogeneity: a weak element peaks at factor x f_t and still dissipates G_f). 1 % (trapezoidal rule
    over 20000 strain increments and the tail beyond the last increment)."""
    prm = rock.kernel_params()
    kt = np.array([factor * rock.tensile_strength / rock.young])
    kc = np.array([factor * rock.compressive_strength / rock.young])
    dt, dc, crack = np.zeros(1), np.zeros(1), np.zeros(1, np.int8)
    nu = rock.poisson
    strains = np.linspace(0, 40 * rock.fracture_energy / (factor * rock.tensile_strength * band), 20001)
    stress = []
    for e in strains:
        s, _ = _update((e, -nu * e, -nu * e, 0.0, 0.0, 0.0), prm, np.array([[band, factor]]), kt, kc, dt, dc,
                       crack)
        stress.append(s[0])
    g = np.trapezoid(stress, strains) * band
    assert abs(g / rock.fracture_energy - 1) < 0.01, g
    # the strain grid steps over the peak: about 8 % of e0 per increment at the finest band
    assert max(stress) == pytest.approx(factor * rock.tensile_strength, rel=5e-3)


def test_uniaxial_compression_onset_is_mohr_coulomb_ucs(rock):
    """Drucker-Prager on the compressive meridian: the shear damage starts at 2c cos(phi)/(1 - sin(phi))."""
    prm = rock.kernel_params()
    ucs_mc = 2 * rock.cohesion * np.cos(np.radians(42.52)) / (1 - np.sin(np.radians(42.52)))
    assert rock.compressive_strength == pytest.approx(ucs_mc, rel=1e-12)
    kt, kc = np.array([rock.tensile_strength / rock.young]), np.array([rock.compressive_strength / rock.young])
    dt, dc, crack = np.zeros(1), np.zeros(1), np.zeros(1, np.int8)
    nu, e0 = rock.poisson, ucs_mc / rock.young
    for f in (0.99, 1.01):
        e = -f * e0
        _update((e, -nu * e, -nu * e, 0.0, 0.0, 0.0), prm, np.array([[1e-3, 1.0]]), kt, kc, dt, dc, crack)
        assert (dc[0] > 0) == (f > 1) and dt[0] == 0.0


def _shear_damage_starts(law, eps):
    """Whether a fresh element of `law` (histories at the onsets) takes shear damage, and no tensile damage,
    in one update to strain eps."""
    kt, kc = np.array([law.tensile_strength / law.young]), np.array([law.compressive_strength / law.young])
    dt, dc, crack = np.zeros(1), np.zeros(1), np.zeros(1, np.int8)
    _update(eps, law.kernel_params(), np.array([[1e-3, 1.0]]), kt, kc, dt, dc, crack)
    assert dt[0] == 0.0
    return dc[0] > 0


def _principal_strain(rock, s1, s3):
    """Strain (tensor shear) of the principal stresses (s1, s3, s3) in Pa, compression negative."""
    nu, young = rock.poisson, rock.young
    return ((s1 - 2 * nu * s3) / young, (s3 - nu * (s1 + s3)) / young, (s3 - nu * (s1 + s3)) / young, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("confining_mpa", [0.0, 2.0, 5.0, 10.0, 40.0])
def test_hoek_brown_onset_is_on_its_envelope(rock, confining_mpa):
    """Material.hoek_brown_m > 0: in triaxial compression the shear damage starts at s1 = s3 + fc sqrt(m s3 /
    fc + 1), fc the same UCS as the Drucker-Prager law's (layer b's m = UCS/BTS - BTS/UCS = 4.98)."""
    import dataclasses
    hb = dataclasses.replace(rock, hoek_brown_m=21.35 / 4.13 - 4.13 / 21.35)
    fc, s3 = hb.compressive_strength, confining_mpa * 1e6
    envelope = s3 + fc * np.sqrt(hb.hoek_brown_m * s3 / fc + 1.0)
    for f in (0.99, 1.01):
        s1 = s3 + f * (envelope - s3)   # 1 % of the deviator either side of the envelope
        assert _shear_damage_starts(hb, _principal_strain(hb, -s1, -s3)) == (f > 1)


@pytest.mark.parametrize("confining_mpa", [0.0, 2.0, 5.0, 10.0, 40.0])
def test_mohr_coulomb_onset_is_on_its_line(rock, confining_mpa):
    """Material.mohr_coulomb_onset: in triaxial compression the shear damage starts at s1 = fc + k s3, k =
    (1 + sin phi) / (1 - sin phi), where the Drucker-Prager cone starts it too (the cone is fitted to this
    meridian)."""
    import dataclasses
    k = (1 + np.sin(np.radians(42.52))) / (1 - np.sin(np.radians(42.52)))
    fc, s3 = rock.compressive_strength, confining_mpa * 1e6
    for law in (dataclasses.replace(rock, mohr_coulomb_onset=True), rock):
        for f in (0.99, 1.01):
            s1 = s3 + f * (fc + (k - 1) * s3)
            assert _shear_damage_starts(law, _principal_strain(law, -s1, -s3)) == (f > 1)


def test_one_shear_envelope_at_a_time(rock):
    import dataclasses
    with pytest.raises(ValueError, match="mohr_coulomb_onset = True with hoek_brown_m = 4.98"):
        dataclasses.replace(rock, mohr_coulomb_onset=True, hoek_brown_m=4.98)


def test_hoek_brown_envelope_lies_below_drucker_prager_under_high_confinement(rock):
    """The two envelopes share the UCS; with layer b's m and phi, Hoek-Brown's curve is the weaker at 40 MPa
    confinement (the point of the law: its strength grows as sqrt(s3), Mohr-Coulomb's linearly)."""
    import dataclasses
    hb = dataclasses.replace(rock, hoek_brown_m=4.98)
    s3, fc = 40e6, rock.compressive_strength
    k = (1 + np.sin(np.radians(42.52))) / (1 - np.sin(np.radians(42.52)))
    dp_onset, hb_onset = [], []
    for law, out in ((rock, dp_onset), (hb, hb_onset)):
        for s1 in np.linspace(s3, s3 + k * 60e6, 601):
            if _shear_damage_starts(law, _principal_strain(law, -s1, -s3)):
                out.append(s1)
                break
    assert hb_onset[0] < 0.8 * dp_onset[0]


@njit
def _trial(h, prm, kt, kc, dmt, dmc):
    return elastic_trial(0, h[0, 0], h[0, 1], h[0, 2], h[1, 0], h[1, 1], h[1, 2], h[2, 0], h[2, 1], h[2, 2],
                         prm, kt, kc, dmt, dmc)[0]


@pytest.mark.parametrize("envelope", [{}, {"hoek_brown_m": 4.98}, {"hoek_brown_m": 17.8},
                                      {"mohr_coulomb_onset": True}])
def test_fast_path_never_skips_a_state_whose_damage_would_grow(rock, envelope):
    """explicit.elastic_trial takes an undamaged element past the damage update only when its bounds say the
    update changes nothing: 20000 random small strains (some triaxial, some sheared) near the onset, for both
    envelopes; in every state it lets through, update_stress leaves both histories and damages as they were."""
    import dataclasses
    law = dataclasses.replace(rock, **envelope)
    prm, rng = law.kernel_params(), np.random.default_rng(7)
    e0 = law.compressive_strength / law.young
    skipped = 0
    for _ in range(20000):
        h = rng.normal(size=(3, 3)) * e0 * rng.uniform(0.05, 0.6)
        h -= np.eye(3) * e0 * rng.uniform(0.0, 3.0)      # confinement up to a few UCS
        kt, kc = np.array([law.tensile_strength / law.young]), np.array([e0 * rng.uniform(1.0, 2.0)])
        dt, dc, crack = np.zeros(1), np.zeros(1), np.zeros(1, np.int8)
        if _trial(h, prm, kt, kc, dt, dc):
            continue
        skipped += 1
        before = (kt[0], kc[0])
        eps = (h[0, 0], h[1, 1], h[2, 2], (h[0, 1] + h[1, 0]) / 2, (h[0, 2] + h[2, 0]) / 2, (h[1, 2] + h[2, 1]) / 2)
        _update(eps, prm, np.array([[1e-3, 1.0]]), kt, kc, dt, dc, crack)
        assert (kt[0], kc[0]) == before and dt[0] == 0.0 and dc[0] == 0.0
    assert skipped > 2000    # the fast path is taken, so the check means something


def test_equibiaxial_compression_crushes_with_hoek_brown_or_mohr_coulomb_at_the_ucs_never_with_the_cone(rock):
    """Plane-stress equibiaxial compression (-p, -p, 0), the state under a Brazilian platen or at a free face
    beside the pick. The Drucker-Prager cone fitted to Mohr-Coulomb's compressive meridian is open there when
    a > 1 / (2 sqrt(3)), i.e. phi > 36.87 deg (layer b: 42.52 deg, a = 0.336): its measure falls as p grows,
    and no p crushes the rock. Hoek-Brown and Mohr-Coulomb ignore s2: the onset is the UCS."""
    import dataclasses
    a, _ = rock.drucker_prager
    assert a > 1 / (2 * np.sqrt(3))
    fc = rock.compressive_strength
    for law, onset in ((rock, None), (dataclasses.replace(rock, hoek_brown_m=4.98), fc),
                       (dataclasses.replace(rock, mohr_coulomb_onset=True), fc)):
        for f in (0.99, 1.01, 10.0):
            p = f * fc
            e_in, e_out = -p * (1 - law.poisson) / law.young, 2 * law.poisson * p / law.young
            assert _shear_damage_starts(law, (e_in, e_in, e_out, 0.0, 0.0, 0.0)) == (onset is not None and p > onset)
