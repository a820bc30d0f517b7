"""Layer aD, the floor of ore body a (clay dolomite, UCS 144.68 MPa, UCS/BTS 17.9).

Calibrates each method to the layer's UCS, BTS and E, runs the indentation and the linear cut, and prints
where each simulation agrees with the measurements in this folder and by how much it does not:

    python cases/chuanyandong/layer_aD.py [--fidelity smoke|coarse|paper] [--out DIR] [--methods dem,fem]
"""
from pathlib import Path

from compare.reconcile import layer_script

if __name__ == "__main__":
    layer_script(Path(__file__).resolve().parent, "aD")
