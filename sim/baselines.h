// Baseline controllers the pipeline compares students with, built in so that a run needs no
// file from the source tree. Each is the text of an example law (tests check that the two stay
// the same).
#pragma once

namespace shiftlaw::sim {

/// examples/delfly_pd.law: the DelFly's flight-code PD (Paparazzi) on pitch, and a PD altitude
/// hold on the flapping frequency.
inline constexpr const char* kDelFlyFlightPd =
    R"(# The DelFly Nimble's flight-code PD (Paparazzi; reference/delfly.md) over shiftlaw's DelFly
# observation vector, plus a PD altitude hold on the flapping frequency.
#   pitch: Gamma_cmd[deg] = 2 (Kp e + Kd e_q) 18/9600, Kp = 7800, Kd = 1000, e = theta_ref - theta
#          = -(29.25 e_theta + 3.75 q) deg = -(0.5105088 e_theta + 0.0654498 q) rad
#   altitude: delta_f = 4 e_z + 3 w Hz (e_z > 0 means below the target: more thrust)
input  e_theta in [-1.6, 1.6]   # theta - theta_ref (rad)
input  q       in [-12, 12]     # pitch rate (rad/s)
input  u       in [-3, 3]       # forward body velocity (m/s)
input  w       in [-3, 3]       # downward body velocity (m/s)
input  e_z     in [-1.5, 1.5]   # z - z_ref (m, z down)
output gamma   in [-0.3141593, 0.3141593]   # dihedral command (rad), +-18 deg
output delta_f in [-8, 5]                   # flapping frequency offset from hover (Hz)
gamma   = -(29.25 * e_theta + 3.75 * q) * 3.14159265358979 / 180
delta_f = 4 * e_z + 3 * w
)";

} // namespace shiftlaw::sim
