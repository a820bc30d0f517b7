"""The YADE JCFpm reference workload (benchmarks/yade-jcfpm): demcut's JCFpm-equivalent law must
give YADE's 17.20 MPa and 73 broken bonds at step 2,000 (README: an independent reimplementation
matched to 0.02 % and exactly in bonds). 0.5 % / +-2 bonds leaves room only for summation order."""
import importlib.util
from pathlib import Path


def test_jcfpm_reference_workload():
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "dem_vs_yade.py"
    spec = importlib.util.spec_from_file_location("dem_vs_yade", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    d = mod.run_demcut(2000, 1)
    assert abs(d["stress_mpa"] - 17.20) / 17.20 < 0.005, d
    assert abs(d["broken_bonds"] - 73) <= 2, d
