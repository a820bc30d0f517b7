"""femcut runs at coarse scale (minutes): mesh objectivity and the coarse calibration of every layer.

Marked slow: `pytest -m slow tests/test_femcut_slow.py`.
"""
import numpy as np
import pytest

import femcut
from compare.metrics import indentation_fmax
from femcut import IndentationSetup, Material, Pick
from femcut.virtual_tests import VirtualTestSetup, brazilian_test

# Table 3 of the reference study: rho g/cm3, UCS MPa, E GPa, nu, BTS MPa, c MPa, phi deg
TABLE3 = {"bU": (2.75, 45.37, 7.50, 0.21, 4.63, 7.25, 54.57), "b": (2.75, 21.35, 3.10, 0.22, 4.13, 4.70, 42.52),
          "bD": (2.74, 28.95, 3.60, 0.23, 4.74, 5.86, 45.94), "a": (2.74, 72.61, 8.50, 0.28, 11.21, 14.26, 47.10),
          "aD": (2.76, 144.68, 76.24, 0.13, 8.08, 16.28, 63.4)}


def lab(layer):
    rho, ucs, e, nu, bts, c, phi = TABLE3[layer]
    return dict(density=rho * 1e3, young=e * 1e9, poisson=nu, ucs=ucs * 1e6, bts=bts * 1e6, cohesion=c * 1e6,
                friction_angle_deg=phi)


def rock(layer):
    d = lab(layer)
    d.pop("ucs")
    return Material.from_lab(**d)


@pytest.mark.slow
def test_bts_mesh_objectivity():
    """Brazilian strength of layer b with 2.5 mm and 1.5 mm elements: the crack band keeps it within 10 %."""
    coarse = brazilian_test(rock("b"), VirtualTestSetup(bts_element=2.5e-3)).strength
    fine = brazilian_test(rock("b"), VirtualTestSetup(bts_element=1.5e-3)).strength
    assert abs(fine / coarse - 1) < 0.10, (coarse, fine)


def _fmax(res):
    """Indentation F-max by compare's chip rule: the largest force up to the first chip of at least the
    set-up's min_chip_volume (the run stops shortly after it)."""
    fmax, _, chipped = indentation_fmax(res.force_cutting, 0.3, res.chip_volume, IndentationSetup().min_chip_volume)
    assert chipped, "no chip within the maximum depth"
    return fmax


@pytest.mark.slow
def test_indentation_fmax_mesh_objectivity():
    """Indentation F-max of layer b with 1.0 mm and 0.75 mm elements in the fine zone: within 10 % (the
    issue's bound; Table 4's own scatter is CV 21-46 %). Both to the first chip, max depth 8 mm."""
    f = [_fmax(femcut.run_indentation(rock("b"), Pick(), IndentationSetup(resolution=h, max_depth=8e-3)))
         for h in (1.0e-3, 0.75e-3)]
    assert abs(f[1] / f[0] - 1) < 0.10, f


@pytest.mark.slow
@pytest.mark.parametrize("layer", sorted(TABLE3))
def test_coarse_calibration_within_10_percent(layer):
    cal = femcut.calibrate(**lab(layer), resolution=1e-3, fidelity="coarse")
    target = lab(layer)
    for key, goal in (("ucs", target["ucs"]), ("bts", target["bts"]), ("young", target["young"])):
        assert abs(cal.achieved[key] / goal - 1) < 0.10, (layer, key, cal.achieved)
