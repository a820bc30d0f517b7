"""The one place where the user's units meet SI.

Solvers work in SI (m, N, Pa, J, s). The user reads and writes MPa, GPa, kN, mm, cm3, kWh/m3, m3/h.
"""
MPA = 1.0e6          # Pa
GPA = 1.0e9          # Pa
KN = 1.0e3           # N
MM = 1.0e-3          # m
CM3 = 1.0e-6         # m3
MM3 = 1.0e-9         # m3
G_CM3 = 1.0e3        # kg/m3
KWH_M3 = 3.6e6       # J/m3 per kWh/m3


def specific_energy_kwh_m3(mean_force_n, length_m, volume_m3):
    """Eq. 5, SE = Fc l / V, in kWh/m3 (force in N, length in m, volume in m3)."""
    if volume_m3 <= 0:
        return float("inf")
    return mean_force_n * length_m / volume_m3 / KWH_M3


def icr_m3_h(se_kwh_m3, energy_transfer_ratio=0.8, cutting_power_kw=200.0):
    """Eq. 6, ICR = k P / SE, in m3/h (P in kW, SE in kWh/m3)."""
    if not se_kwh_m3 > 0:
        return float("nan")
    return energy_transfer_ratio * cutting_power_kw / se_kwh_m3
