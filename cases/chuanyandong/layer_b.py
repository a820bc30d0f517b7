"""Layer b, phosphate ore body b (dolomitic phosphate rock, UCS 21.35 MPa; the paper's simulated layer).

Calibrates each method to the layer's UCS, BTS and E, runs the indentation and the linear cut, and prints
where each simulation agrees with the measurements in this folder and by how much it does not:

    python cases/chuanyandong/layer_b.py [--fidelity smoke|coarse|paper] [--out DIR] [--methods dem,fem]
"""
from pathlib import Path

from compare.reconcile import layer_script

if __name__ == "__main__":
    layer_script(Path(__file__).resolve().parent, "b")
