# The robustness study (`gustguard-sim --suite robustness`): a seeded Monte Carlo over model
# errors. Every draw changes the plant alone (plant.parameter_overrides; the controllers keep the
# paper set), and every scheme flies every draw at the comparison gust. docs/results.md,
# "Robustness to model error".
name: robustness
description: plant errors in stiffness, flap effectiveness, airspeed, pitch damping, actuator and sensors
draws: 500
quick_draws: 8        # --quick
seed: 20261224        # draw i takes its values from (seed, i) alone: shards draw the same values
duration_s: 5.0
gust_mps: 4.0
lco_removed_deg: 0.05  # a draw's LCO is removed when half its last second's peak-to-peak is below
# The base scenarios flown (deploy/scenarios/<name>.yaml), each under the label given.
schemes:
  nmpc: nmpc_100hz_g4
  robust_nmpc: robust_nmpc_g4
  indi_robust_nmpc_online: indi_robust_nmpc_online_g4
  disturbance_aware_nmpc: disturbance_aware_nmpc_g4
  indi_robust_nmpc_corrected: indi_robust_nmpc_corrected_g4
# Each factor is drawn uniformly in its range, independently. A factor is a scalar parameter of
# the wing (deploy/params/paper.yaml), `k_a0` (k_a's linear coefficient c0), `flap` (c_mb and c_lb
# together) or `sensor_delay_ms` (whole milliseconds). `scale` multiplies the model's value,
# `value` sets it; `log: true` draws uniformly in the logarithm (a factor as likely halved as
# doubled).
factors:
  k_a0: {scale: [0.8, 1.2]}
  flap: {scale: [0.5, 1.5]}
  U: {value: [13.0, 17.0]}           # [m/s]
  c_a: {scale: [0.5, 2.0], log: true}
  w_c: {value: [30.0, 60.0]}         # [rad/s]
  sensor_delay_ms: {value: [0, 3]}   # [ms]
# Sensor noise of every draw: the reference noise (docs/indi.md) times a factor drawn in this
# range, per state h, alpha, hdot, alphadot, beta [m, rad, m/s, rad/s, rad].
noise_std: [1.0e-4, 1.0e-3, 1.0e-3, 1.0e-2, 1.0e-3]
noise_scale: [0.0, 1.0]
