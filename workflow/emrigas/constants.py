"""Physical constants, SI unless stated (values of ``docs/physics.md`` section 1, used everywhere)."""

MTSUN_SI = 4.925490947641267e-06  # G Msun / c^3 [s]
YRSID_SI = 31558149.763545595  # sidereal year [s]
GPC_S = 1.0292712503e17  # 1 Gpc / c [s]
AU_S = 499.00478383615643  # 1 AU / c [s]
G_SI = 6.67430e-11  # [m^3 kg^-1 s^-2]
C_SI = 299792458.0  # [m/s]
MSUN_SI = 1.988409870698051e30  # [kg]
